#version 460
#extension GL_GOOGLE_include_directive : require
// restir-di, spatial reuse (run twice per view): the pixel's reservoir merged with
// LANTERN_RESTIR_NEIGHBOURS random neighbours' within rp.radius pixels whose surface is the
// same (10 % depth, 25° normal, from what the reservoirs recorded), each sample resampled with
// the generalized balance heuristic's MIS weight M_i p̂_i(y) / Σ_j M_j p̂_j(y) over the merged
// reservoirs j, each p̂ at its own pixel (Lin et al. 2022; (k+1)² target evaluations, no ray).
// The plain 1/M weights (Bitterli et al. 2020) gave a neighbour's sample M_i / ΣM of the pixel
// however much brighter it is here than there: wherever p̂ changes fast from pixel to pixel
// (a light a few cm from a surface, grazing light) that made fireflies — on the arena both
// spatial passes took the per-frame relMSE from temporal reuse's 0.0007 up to 0.0028. Picking
// by 1/M and correcting only the kept sample's weight (their Eq. 22 variant) was worse still
// (0.014): where every reservoir holds the same light, its W then depends on which copy won.
// Biased by default (the weights leave out visibility: a neighbour's blocked sample still
// counts there, so light darkens and leaks at shadow edges; the last pass's one ray a pixel is
// RestirCommon.glsl's shadeOneRay, which feeds the history); with LANTERN_RESTIR_UNBIASED the
// kept sample's weight is rescaled to the weights with visibility (a shadow ray from each merged
// neighbour; the sample's own reservoir saw it, as every pass's output is then
// visibility-checked at its own pixel).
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
    // The merged reservoirs (the centre first) and their pixels' surfaces, for the MIS weights.
    const int kMerged = LANTERN_RESTIR_NEIGHBOURS + 1;
    ReservoirGpu res[kMerged];
    Pixel pix[kMerged];
    res[0] = centre;
    pix[0] = px;
    int count = 1;
    for (int k = 0; k < LANTERN_RESTIR_NEIGHBOURS; ++k) {
        float a = random01() * 2.0 * kPi;
        float r = rp.radius * sqrt(random01());
        ivec2 q = p + ivec2(round(vec2(cos(a), sin(a)) * r));
        if (q == p || q.x < 0 || q.y < 0 || q.x >= width || q.y >= height) continue;
        ReservoirGpu n = reservoir_regions[rp.in_region].r[uint(q.y * width + q.x)];
        if (!similarSurface(px.depth, px.ng, n.depth, reservoirNormal(n))) continue;
        if (!loadPixel(rp.view, q, pix[count])) continue;
        res[count] = n;
        ++count;
    }
    // Resampling weight of reservoir i's sample y: m_i(y) · p̂_here(y) · W_i with the
    // generalized balance heuristic m_i(y) = M_i p̂_i(y) / Σ_j M_j p̂_j(y) (each p̂ at its own
    // pixel, visibility left out); then W = w_sum / p̂_here(y). kept_sum: Σ_j M_j p̂_j(y) of the
    // kept sample.
    // Each reservoir's confidence: its M, a neighbour's scaled by min(1, m_ref / the centre's M)
    // (rp.neighbour_m_ref; 0: plain M), so a neighbour's long history counts
    // fully where this pixel's own is short (a disocclusion) and less where it is long. Any
    // confidences keep the balance heuristic's weights summing to one.
    float conf[kMerged];
    float m_ref = rp.neighbour_m_ref;
    float scale = m_ref > 0.0 ? min(1.0, m_ref / max(res[0].m, 1.0)) : 1.0;
    for (int i = 0; i < count; ++i) conf[i] = i == 0 ? res[0].m : res[i].m * scale;
    Builder b = emptyBuilder();
    float kept_sum = 0.0;
    for (int i = 0; i < count; ++i) {
        ReservoirGpu ri = res[i];
        float w = 0.0, p_here = 0.0, sum = 0.0;
        if (ri.light != LANTERN_RESTIR_NO_LIGHT && ri.weight > 0.0) {
            p_here = targetPdf(px, ri.light, ri.bary);
            float own = 0.0;
            for (int j = 0; j < count; ++j) {
                float t = j == 0 ? p_here : targetPdf(pix[j], ri.light, ri.bary);
                if (j == i) own = t;
                sum += conf[j] * t;
            }
            if (sum > 0.0) w = conf[i] * own / sum * p_here * ri.weight;
        }
        if (addSample(b, ri.light, ri.bary, w, conf[i], p_here)) kept_sum = sum;
    }
    float m_norm = 1.0;
    if ((rp.flags & LANTERN_RESTIR_UNBIASED) != 0u && b.light != LANTERN_RESTIR_NO_LIGHT &&
        kept_sum > 0.0) {
        // The weights again with visibility: Σ_j M_j p̂_j V_j / Σ_j M_j p̂_j, a neighbour's V_j by
        // a shadow ray from it (the centre's is the final ray's: blocked, the light is 0).
        float seen = conf[0] * b.p_hat;
        for (int j = 1; j < count; ++j) {
            float t = targetPdf(pix[j], b.light, b.bary);
            if (t > 0.0 && visible(pix[j], b.light, b.bary)) seen += conf[j] * t;
        }
        m_norm = seen / kept_sum;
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
    if ((rp.flags & LANTERN_RESTIR_WRITE_BACK) != 0u) {
        // One ray a pixel: the shaded sample's, or the merge's candidate's where the shaded
        // one was seen here last frame; what it finds goes into the history (RestirCommon).
        uint fallback_index = out_index + fallbackOffset(v);
        ReservoirGpu hist = reservoir_regions[rp.history_region].r[out_index];
        ReservoirGpu fallback = reservoir_regions[rp.history_region].r[fallback_index];
        if (shadeOneRay(p, px, out_r, hist, fallback))
            reservoir_regions[rp.history_region].r[out_index] = hist;
    } else if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u) {
        shadeOut(p, px, out_r, true, traced, out_r.bary);
    }
    reservoir_regions[rp.out_region].r[out_index] = out_r;
}
