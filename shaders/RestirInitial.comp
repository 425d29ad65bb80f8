#version 460
#extension GL_GOOGLE_include_directive : require
// restir-di, pass 1 per view: LANTERN_RESTIR_CANDIDATES light samples drawn from the frame's
// alias table over every light (point lights, then the emissive triangles; source pdf = the
// power share, a triangle's divided by its area with the point uniform on it), resampled by p̂
// (RIS); then, with LANTERN_RESTIR_TEMPORAL, the reservoir at the pixel's previous position in
// the same view id's history merged in (its M capped at LANTERN_RESTIR_TEMPORAL_CAP × this
// one's) unless the surface there differs. One ray a pixel (LANTERN_RESTIR_WRITE_BACK): no ray
// here; the merge's fallback (the loser alone) is stored beside the history for the last
// pass's ray (RestirCommon.glsl's shadeOneRay). The three-ray design (LANTERN_RESTIR_VISIBILITY:
// the unbiased mode's) traces the kept candidate (blocked: W = 0, the sample stays for M) and
// a history sample that wins, so what this pass writes is visibility-checked.
#include "RestirCommon.glsl"

ReservoirGpu initialCandidates(Pixel px) {
    Builder b = emptyBuilder();
    uint points = frame.counts.x;
    uint n = points + rp.triangles;
    if (n == 0u) return finish(b, px);
    for (int k = 0; k < LANTERN_RESTIR_CANDIDATES; ++k) {
        uint i = min(uint(random01() * float(n)), n - 1u);
        AliasEntryGpu e = alias_table[i];
        if (random01() >= e.prob) i = e.alias;
        float source = alias_table[i].pdf;
        if (source <= 0.0) {
            b.m += 1.0;
            continue;
        }
        uint id = i;
        vec2 bary = vec2(0.0);
        if (i >= points) {
            id = LANTERN_RESTIR_TRIANGLE_BIT | (i - points);
            float u1 = random01();
            bary = uniformTriangleBary(u1, random01());
            source /= emissive_triangles[i - points].p0_area.w;
        }
        float p_hat = targetPdf(px, id, bary);
        addSample(b, id, bary, p_hat / source, 1.0, p_hat);
    }
    ReservoirGpu r = finish(b, px);
    if ((rp.flags & LANTERN_RESTIR_VISIBILITY) != 0u && r.light != LANTERN_RESTIR_NO_LIGHT &&
        !visible(px, r.light, r.bary))
        r.weight = 0.0;
    return r;
}

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[rp.view];
    int width = int(v.viewport.z);
    if (p.x >= width || p.y >= int(v.viewport.w)) return;
    uint out_index = uint(p.y * width + p.x);
    Pixel px;
    if (!loadPixel(rp.view, p, px)) {
        reservoir_regions[rp.out_region].r[out_index] = skyReservoir();
        ReservoirGpu sky = skyReservoir();
        if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u)
            shadeOut(p, px, sky, false, LANTERN_RESTIR_NO_LIGHT, vec2(0.0));
        return;
    }
    seedRandom(p, 0u);
    ReservoirGpu r = initialCandidates(px);
    // The initial sample's ray said visible where W is still > 0 (without
    // LANTERN_RESTIR_VISIBILITY no ray: the shaded sample's is the pixel's one ray).
    const bool rays = (rp.flags & LANTERN_RESTIR_VISIBILITY) != 0u;
    uint traced = rays && r.weight > 0.0 ? r.light : LANTERN_RESTIR_NO_LIGHT;
    vec2 traced_bary = r.bary;
    // What the merge keeps where its winner turns out blocked: the loser alone over both M
    // (the three-ray design's result had it traced the winner first). Stored beside the
    // history (LANTERN_RESTIR_WRITE_BACK) for the last pass's ray.
    ReservoirGpu fallback = finish(emptyBuilder(), px);
    fallback.m = r.m;
    bool known = false;  // the merge kept the history's sample, traced visible here last frame
    vec4 motion = texelFetch(motion_targets[rp.view], p, 0);
    if ((rp.flags & LANTERN_RESTIR_TEMPORAL) != 0u && motion.z > 0.5) {
        vec2 prev = (vec2(p) + 0.5 + motion.xy) * vec2(rp.prev_width, rp.prev_height) /
                    v.viewport.zw;
        ivec2 q = ivec2(floor(prev));
        if (q.x >= 0 && q.y >= 0 && q.x < int(rp.prev_width) && q.y < int(rp.prev_height)) {
            ReservoirGpu h = reservoir_regions[rp.in_region].r[uint(q.y) * rp.prev_width + uint(q.x)];
            // motion.w: this point's view depth in the previous camera, against the depth the
            // history's reservoir was made at.
            if (similarSurface(motion.w, px.ng, h.depth, reservoirNormal(h))) {
                Builder b = emptyBuilder();
                float p_c = targetPdf(px, r.light, r.bary);
                float w_c = p_c * r.weight * r.m;
                addSample(b, r.light, r.bary, w_c, r.m, p_c);
                float m_h = min(h.m, float(LANTERN_RESTIR_TEMPORAL_CAP) * r.m);
                float p_h = targetPdf(px, h.light, h.bary);
                float w_h = p_h * h.weight * m_h;
                bool h_won = addSample(b, h.light, h.bary, w_h, m_h, p_h);
                known = h_won && (h.pad & 1u) != 0u;
                Builder lost = emptyBuilder();
                lost.m = b.m;
                if (h_won)
                    addSample(lost, r.light, r.bary, w_c, 0.0, p_c);
                else
                    addSample(lost, h.light, h.bary, w_h, 0.0, p_h);
                fallback = finish(lost, px);
                r = finish(b, px);
                // bit 1: known; bit 2: the history won (the fallback is the candidate alone),
                // for shadeOneRay.
                r.pad = (known ? 2u : 0u) | (h_won ? 4u : 0u);
            }
        }
    }
    // The history's sample won: trace it here too, so the reservoir stored as next frame's
    // history (the temporal result) never keeps a light this pixel no longer sees (a moved
    // light or occluder), whether or not a spatial pass follows.
    if (rays && r.weight > 0.0 && !sameSample(r.light, r.bary, traced, traced_bary)) {
        if (visible(px, r.light, r.bary)) {
            traced = r.light;
            traced_bary = r.bary;
        } else {
            r.weight = 0.0;
        }
    }
    const bool shade = (rp.flags & LANTERN_RESTIR_SHADE) != 0u;
    if ((rp.flags & LANTERN_RESTIR_WRITE_BACK) != 0u) {
        // The last pass's ray (this one's, without spatial passes) goes into r, the history;
        // else the fallback waits beside the history for the last pass.
        if (shade) {
            ReservoirGpu shaded = r;
            shadeOneRay(p, px, shaded, r, fallback);
        } else {
            reservoir_regions[rp.in_region].r[out_index + fallbackOffset(v)] = fallback;
        }
    } else if (shade) {
        shadeOut(p, px, r, true, traced, traced_bary);
    }
    reservoir_regions[rp.out_region].r[out_index] = r;
}
