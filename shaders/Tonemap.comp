#version 460
#extension GL_GOOGLE_include_directive : require
#include "shared/Gpu.h"

layout(set = 0, binding = 0) uniform sampler2D hdr_views[LANTERN_MAX_VIEWS];
// runtime/platform/BitmapFont.h's GPU layout: 96 glyphs x 8 rows, bit 4 leftmost.
layout(set = 0, binding = 1, std430) readonly buffer FontBlock { uint glyphs[]; };
// LANTERN_HUD_CHARS characters per view, 0 ends the line.
layout(set = 0, binding = 2, std430) readonly buffer HudBlock { uint hud[]; };
layout(push_constant) uniform TonemapBlock {
    uvec4 view_rect;  // x: view index, y: HUD scale (0: none), zw: view size in pixels
    vec4 params;      // x: exposure
} pc;

layout(location = 0) in vec2 in_uv;
layout(location = 0) out vec4 out_color;

// ACES filmic fit by Krzysztof Narkowicz (2015), applied per channel.
vec3 acesFilm(vec3 x) {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

bool glyphPixel(uint view, ivec2 cell_pixel) {
    // cell_pixel: pixel in font units relative to the HUD's top-left corner.
    if (cell_pixel.x < 0 || cell_pixel.y < 0) return false;
    uint index = uint(cell_pixel.x) / 6u;
    uint col = uint(cell_pixel.x) % 6u;
    uint row = uint(cell_pixel.y);
    if (index >= uint(LANTERN_HUD_CHARS) || row >= 7u || col >= 5u) return false;
    uint base = view * uint(LANTERN_HUD_CHARS);
    for (uint i = 0u; i <= index; ++i) {
        if (hud[base + i] == 0u) return false;  // the line ended before this cell
    }
    uint c = hud[base + index];
    uint g = (c >= 32u && c <= 126u) ? c - 32u : 95u;
    return ((glyphs[g * 8u + row] >> (4u - col)) & 1u) != 0u;
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 hdr = texelFetch(hdr_views[pc.view_rect.x], p, 0).rgb;
    vec3 color = acesFilm(hdr * pc.params.x);  // linear: the sRGB target view encodes it
    int scale = int(pc.view_rect.y);
    if (scale > 0) {
        ivec2 q = (p - ivec2(4 * scale)) / scale;  // 4 px margin
        if (glyphPixel(pc.view_rect.x, q)) color = vec3(1.0);
        else if (glyphPixel(pc.view_rect.x, q - ivec2(1))) color = vec3(0.005);  // shadow, 0.06 encoded
    }
    out_color = vec4(color, 1.0);
}
