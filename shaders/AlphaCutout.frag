#version 460
#extension GL_GOOGLE_include_directive : require
#include "Common.glsl"

layout(location = 0) in vec2 in_uv0;
layout(location = 1) in vec2 in_uv1;

// Depth-only passes (sun shadow map, view depth pre-pass) of alpha-masked and blended
// surfaces: they write depth where they are solid enough. Opaque draws use pipelines
// without a fragment shader, so the rasterizer keeps its early depth tests.
void main() {
    MaterialGpu m = materials[draw.material];
    float alpha = m.base_color.a;
    if (m.texture_a.x >= 0) alpha *= sampleMaterialTexture(0, m.texture_a.x, in_uv0, in_uv1, m.texture_b.w).a;
    float cutoff = m.texture_b.y == LANTERN_ALPHA_MASK ? m.emissive.a : 0.5;
    if (alpha < cutoff) discard;
}
