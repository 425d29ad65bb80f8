#version 460
#extension GL_GOOGLE_include_directive : require
// restir-di, spatial reuse (run twice per view): the pixel's reservoir merged with
// LANTERN_RESTIR_NEIGHBOURS random neighbours' within rp.radius pixels whose surface is the
// same (10 % depth, 25° normal, from what the reservoirs recorded). Biased: a neighbour's
// sample is not re-traced from this pixel, so light may leak a few pixels past a shadow edge.
#include "RestirCommon.glsl"

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[rp.view];
    int width = int(v.viewport.z), height = int(v.viewport.w);
    if (p.x >= width || p.y >= height) return;
    uint out_index = uint(p.y * width + p.x);
    ReservoirGpu centre = reservoir_regions[rp.in_region].r[uint(p.y * width + p.x)];
    Pixel px;
    if (!loadPixel(rp.view, p, px)) {
        if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u)
            shadeOut(p, px, centre, false, LANTERN_RESTIR_NO_LIGHT);
        reservoir_regions[rp.out_region].r[out_index] = centre;
        return;
    }
    seedRandom(p, 1u);
    Builder b = emptyBuilder();
    mergeReservoir(b, px, centre, centre.m);
    for (int k = 0; k < LANTERN_RESTIR_NEIGHBOURS; ++k) {
        float a = random01() * 2.0 * kPi;
        float r = rp.radius * sqrt(random01());
        ivec2 q = p + ivec2(round(vec2(cos(a), sin(a)) * r));
        if (q == p || q.x < 0 || q.y < 0 || q.x >= width || q.y >= height) continue;
        ReservoirGpu n = reservoir_regions[rp.in_region].r[uint(q.y * width + q.x)];
        if (!similarSurface(px.depth, px.ng, n.depth, n.normal.xyz)) continue;
        mergeReservoir(b, px, n, n.m);
    }
    ReservoirGpu out_r = finish(b, px);
    if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u)
        shadeOut(p, px, out_r, true, LANTERN_RESTIR_NO_LIGHT);
    reservoir_regions[rp.out_region].r[out_index] = out_r;
}
