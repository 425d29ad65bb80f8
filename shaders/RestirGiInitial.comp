#version 460
#extension GL_GOOGLE_include_directive : require
// restir-gi, pass 1 per view: one cosine-weighted ray per pixel, its sample (hit + outgoing
// radiance, or the sky) made a reservoir (M = 1, W = 1 / pdf where p̂ > 0); then, with
// LANTERN_RESTIR_TEMPORAL, the reservoir at the pixel's previous position in the same view
// id's history merged in (its M capped at LANTERN_RESTIR_GI_TEMPORAL_CAP × this one's) unless
// the surface there differs (10 % depth, 25° normal). The result is the view id's temporal
// reservoir (out_region: its history slot), which the spatial pass reads and the next frame's
// pass reprojects: spatial reuse never feeds back into the history.
#include "RestirGiCommon.glsl"

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[rp.view];
    int width = int(v.viewport.z);
    if (p.x >= width || p.y >= int(v.viewport.w)) return;
    uint out_index = uint(p.y * width + p.x);
    Pixel px;
    if (!loadPixel(rp.view, p, px)) {
        GiReservoirGpu none = emptyGiReservoir();
        gi_regions[rp.out_region].r[out_index] = none;
        if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u) shadeGi(p, px, none, false, false);
        return;
    }
    seedRandom(p, 2u);
    GiBuilder b = emptyGiBuilder();
    vec3 dir = cosineDirection(px.s.n);
    float pdf = max(dot(px.s.n, dir), 0.0) / kPi;
    if (dot(dir, px.ng) > 0.0 && pdf > 0.0) {
        GiSample s = traceSample(px, dir, false);
        float p_hat = giTarget(px, s);
        addGiSample(b, s, p_hat / pdf, 1.0, p_hat);
    } else {
        b.m = 1.0;  // a ray into the surface: a sample of 0
    }
    GiReservoirGpu r = finishGi(b, px);
    bool fresh = true;
    vec4 motion = texelFetch(motion_targets[rp.view], p, 0);
    if ((rp.flags & LANTERN_RESTIR_TEMPORAL) != 0u && motion.z > 0.5) {
        vec2 prev = (vec2(p) + 0.5 + motion.xy) * vec2(rp.prev_width, rp.prev_height) /
                    v.viewport.zw;
        ivec2 q = ivec2(floor(prev));
        if (q.x >= 0 && q.y >= 0 && q.x < int(rp.prev_width) && q.y < int(rp.prev_height)) {
            GiReservoirGpu h = gi_regions[rp.in_region].r[uint(q.y) * rp.prev_width + uint(q.x)];
            // motion.w: this point's view depth in the previous camera.
            if (similarSurface(motion.w, px.ng, h.surface.w, h.surface.xyz)) {
                GiBuilder t = emptyGiBuilder();
                addGiSample(t, b.s, b.p_hat * r.position.w * r.normal.w, r.normal.w, b.p_hat);
                mergeGi(t, px, h, min(h.normal.w, float(LANTERN_RESTIR_GI_TEMPORAL_CAP) * r.normal.w),
                        1.0);
                fresh = t.s.position == b.s.position;
                r = finishGi(t, px);
            }
        }
    }
    if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u) shadeGi(p, px, r, true, !fresh);
    gi_regions[rp.out_region].r[out_index] = r;
}
