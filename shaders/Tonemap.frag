#version 460
#extension GL_GOOGLE_include_directive : require
// Tonemap as a full-screen triangle (Renderer: CPU devices) into the 8-bit target, which
// holds sRGB-encoded bytes either way (Tonemap.glsl encodes).
#include "Tonemap.glsl"

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(tonemapPixel(ivec2(gl_FragCoord.xy)), 1.0);
}
