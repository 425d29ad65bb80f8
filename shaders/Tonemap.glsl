// Tonemap of one pixel (ACES, HUD text, sRGB encode), shared by Tonemap.comp (GPUs) and
// Tonemap.frag (CPU devices): set 0 and the push block.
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
    // The host writes 0 into every cell from the line's end on (RendererFrame.cpp), so this
    // cell's own 0 says the line ended before it. No walk over the cells before it: a CPU
    // device runs a loop for as long as any pixel of its block needs it, returned or not,
    // and that walk was half of this pass at 640x360 on lavapipe.
    uint c = hud[view * uint(LANTERN_HUD_CHARS) + index];
    if (c == 0u) return false;
    uint g = (c >= 32u && c <= 126u) ? c - 32u : 95u;
    return ((glyphs[g * 8u + row] >> (4u - col)) & 1u) != 0u;
}

// The sRGB transfer function (IEC 61966-2-1), what an sRGB attachment did on store. Its
// c^(1/2.4) by three square roots (Ian Taylor's fit, within 0.0016, 0.4 of an 8-bit step,
// of pow on [0.0031, 1]):
// llvmpipe's pow is exp2(log2) per channel and made this pass 25 % slower than the sRGB
// attachment's encode.
vec3 srgbEncode(vec3 c) {
    vec3 s1 = sqrt(c);
    vec3 s2 = sqrt(s1);
    vec3 s3 = sqrt(s2);
    vec3 hi = 0.585122381 * s1 + 0.783140355 * s2 - 0.368262736 * s3;
    return mix(clamp(hi, 0.0, 1.0), c * 12.92, lessThanEqual(c, vec3(0.0031308)));
}

// The view's pixel p, tonemapped, with the HUD drawn over it, sRGB-encoded.
vec3 tonemapPixel(ivec2 p) {
    vec3 hdr = texelFetch(hdr_views[pc.view_rect.x], p, 0).rgb;
    vec3 color = acesFilm(hdr * pc.params.x);
    int scale = int(pc.view_rect.y);
    if (scale > 0) {
        // 4 px margin. A float divide truncated, as the integer one truncates (exact: the
        // operands are small integers): llvmpipe has no vector integer divide by a
        // non-constant and splits it into one divide per lane, for every pixel.
        ivec2 q = ivec2(vec2(p - ivec2(4 * scale)) / float(scale));
        if (glyphPixel(pc.view_rect.x, q)) color = vec3(1.0);
        else if (glyphPixel(pc.view_rect.x, q - ivec2(1))) color = vec3(0.005);  // shadow, 0.06 encoded
    }
    return srgbEncode(color);
}
