#version 460
#extension GL_GOOGLE_include_directive : require
// The lighting pass as a full-screen triangle added onto hdr (Renderer: CPU devices, where
// it is ~10 % cheaper than DeferredLighting.comp; a rasterizer that shades whole blocks of
// pixels, llvmpipe's 4x4, wastes none of them on a full-screen triangle).
#include "DeferredLighting.glsl"

layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(shade(views[draw.view], ivec2(gl_FragCoord.xy)), 0.0);
}
