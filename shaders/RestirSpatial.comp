#version 460
#extension GL_GOOGLE_include_directive : require
// restir-di, spatial reuse (run twice per view): the pixel's reservoir merged with
// LANTERN_RESTIR_NEIGHBOURS random neighbours' within rp.radius pixels whose surface is the
// same (10 % depth, 25° normal, from what the reservoirs recorded). Biased by default (W
// normalised by every merged M): a neighbour's sample may be blocked here or have no target
// here, so light leaks past shadow edges and darkens where neighbours see other lights. With
// LANTERN_RESTIR_UNBIASED the kept sample is normalised by Z, the M of the merged reservoirs
// (centre included) whose pixel gives it a non-zero target and an unblocked shadow ray
// (Bitterli et al. 2020, the 1/Z weights with visibility): one ray per merged neighbour.
#include "RestirCommon.glsl"

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[rp.view];
    int width = int(v.viewport.z), height = int(v.viewport.w);
    if (p.x >= width || p.y >= height) return;
    uint out_index = uint(p.y * width + p.x);
    ReservoirGpu centre = reservoir_regions[rp.in_region].r[uint(p.y * width + p.x)];
    // The temporal result becomes the view's history (no spatial output feeds back).
    if ((rp.flags & LANTERN_RESTIR_STORE_HISTORY) != 0u)
        reservoir_regions[rp.history_region].r[out_index] = centre;
    Pixel px;
    if (!loadPixel(rp.view, p, px)) {
        if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u)
            shadeOut(p, px, centre, false, LANTERN_RESTIR_NO_LIGHT, vec2(0.0));
        reservoir_regions[rp.out_region].r[out_index] = centre;
        return;
    }
    seedRandom(p, 1u);
    Builder b = emptyBuilder();
    mergeReservoir(b, px, centre, centre.m);
    // The merged neighbours (pixel, M), for the unbiased normalisation.
    ivec2 merged[LANTERN_RESTIR_NEIGHBOURS];
    float merged_m[LANTERN_RESTIR_NEIGHBOURS];
    int count = 0;
    for (int k = 0; k < LANTERN_RESTIR_NEIGHBOURS; ++k) {
        float a = random01() * 2.0 * kPi;
        float r = rp.radius * sqrt(random01());
        ivec2 q = p + ivec2(round(vec2(cos(a), sin(a)) * r));
        if (q == p || q.x < 0 || q.y < 0 || q.x >= width || q.y >= height) continue;
        ReservoirGpu n = reservoir_regions[rp.in_region].r[uint(q.y * width + q.x)];
        if (!similarSurface(px.depth, px.ng, n.depth, reservoirNormal(n))) continue;
        mergeReservoir(b, px, n, n.m);
        merged[count] = q;
        merged_m[count] = n.m;
        ++count;
    }
    float m_norm = b.m;
    if ((rp.flags & LANTERN_RESTIR_UNBIASED) != 0u && b.light != LANTERN_RESTIR_NO_LIGHT) {
        // The centre could have produced the sample (its target here is b.p_hat > 0; its
        // visibility here is the final shadow ray's); each neighbour where its own surface
        // gives it a target and sees it.
        m_norm = centre.m;
        for (int k = 0; k < count; ++k) {
            Pixel qx;
            if (!loadPixel(rp.view, merged[k], qx)) continue;
            if (targetPdf(qx, b.light, b.bary) <= 0.0) continue;
            if (!visible(qx, b.light, b.bary)) continue;
            m_norm += merged_m[k];
        }
    }
    ReservoirGpu out_r = finishWith(b, px, m_norm);
    // Unbiased: every pass's output estimates the shadowed light at its own pixel (W = 0
    // where the kept sample is blocked here), as the next pass's Z assumes.
    uint traced = LANTERN_RESTIR_NO_LIGHT;
    if ((rp.flags & LANTERN_RESTIR_UNBIASED) != 0u && out_r.weight > 0.0) {
        if (visible(px, out_r.light, out_r.bary))
            traced = out_r.light;
        else
            out_r.weight = 0.0;
    }
    if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u) shadeOut(p, px, out_r, true, traced, out_r.bary);
    reservoir_regions[rp.out_region].r[out_index] = out_r;
}
