#version 460
#extension GL_GOOGLE_include_directive : require
// restir-gi, spatial reuse: the pixel's temporal reservoir merged with
// LANTERN_RESTIR_GI_NEIGHBOURS random neighbours' within rp.radius pixels whose surface is the
// same (10 % depth, 25° normal), each neighbour's sample weighted by the reconnection
// Jacobian from that pixel's point to this one. Biased: no visibility ray while merging and
// the 1/M normalisation (a neighbour's sample may be one this pixel could not have drawn);
// the kept sample gets its visibility ray when the pass shades.
#include "RestirGiCommon.glsl"

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[rp.view];
    int width = int(v.viewport.z), height = int(v.viewport.w);
    if (p.x >= width || p.y >= height) return;
    uint out_index = uint(p.y * width + p.x);
    GiReservoirGpu centre = gi_regions[rp.in_region].r[out_index];
    Pixel px;
    if (!loadPixel(rp.view, p, px)) {
        if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u) shadeGi(p, px, centre, false, false);
        gi_regions[rp.out_region].r[out_index] = centre;
        return;
    }
    seedRandom(p, 3u);
    GiBuilder b = emptyGiBuilder();
    mergeGi(b, px, centre, centre.normal.w, 1.0);
    for (int k = 0; k < LANTERN_RESTIR_GI_NEIGHBOURS; ++k) {
        float a = random01() * 2.0 * kPi;
        float r = rp.radius * sqrt(random01());
        ivec2 q = p + ivec2(round(vec2(cos(a), sin(a)) * r));
        if (q == p || q.x < 0 || q.y < 0 || q.x >= width || q.y >= height) continue;
        GiReservoirGpu n = gi_regions[rp.in_region].r[uint(q.y * width + q.x)];
        // A neighbour whose sample brings nothing (W = 0) still counts its M: skipping it
        // would divide by too few candidates and brighten everything dark rays surround.
        if (!similarSurface(px.depth, px.ng, n.surface.w, n.surface.xyz)) continue;
        Pixel qx;
        if (!loadPixel(rp.view, q, qx)) continue;
        float jacobian = n.position.w > 0.0
                             ? reconnectionJacobian(qx.world, px.world, reservoirSample(n))
                             : 0.0;
        mergeGi(b, px, n, n.normal.w, jacobian);
    }
    GiReservoirGpu out_r = finishGi(b, px);
    // Even the centre's own sample gets the ray: it may be a reprojected one.
    if ((rp.flags & LANTERN_RESTIR_SHADE) != 0u) shadeGi(p, px, out_r, true, true);
    gi_regions[rp.out_region].r[out_index] = out_r;
}
