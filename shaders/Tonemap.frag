#version 460
#extension GL_GOOGLE_include_directive : require
#include "shared/Gpu.h"

layout(set = 0, binding = 0) uniform sampler2D hdr_views[LANTERN_MAX_VIEWS];
layout(push_constant) uniform TonemapBlock {
    uvec4 view_rect;  // x: view index, y: 0, zw: view size in pixels
    vec4 params;      // x: exposure
} pc;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

// ACES filmic fit by Krzysztof Narkowicz (2015), applied per channel.
vec3 acesFilm(vec3 x) {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

vec3 linearToSrgb(vec3 c) {
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 hdr = texelFetch(hdr_views[pc.view_rect.x], p, 0).rgb;
    out_color = vec4(linearToSrgb(acesFilm(hdr * pc.params.x)), 1.0);
}
