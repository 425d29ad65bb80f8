#version 460
#extension GL_GOOGLE_include_directive : require
// restir-gi's brute-force estimate (RenderToggles::restir_gi_brute_force, tests): per pixel
// LANTERN_RESTIR_GI_BRUTE_RAYS cosine rays, each hit lit by every point light (a shadow ray
// each) and the sun, written where the GI image goes. No reservoirs: what restir-gi converges
// to (up to its bias), one frame's noise averaging out over a test's frames.
#include "RestirGiCommon.glsl"

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[rp.view];
    if (p.x >= int(v.viewport.z) || p.y >= int(v.viewport.w)) return;
    Pixel px;
    vec3 sum = vec3(0.0);
    if (loadPixel(rp.view, p, px)) {
        seedRandom(p, 4u);
        for (int k = 0; k < LANTERN_RESTIR_GI_BRUTE_RAYS; ++k) {
            vec3 dir = cosineDirection(px.s.n);
            // Cosine sampling: the estimate of ∫ L cos / π is the mean of L.
            if (dot(dir, px.ng) > 0.0) sum += traceSample(px, dir, true).radiance;
        }
        sum /= float(LANTERN_RESTIR_GI_BRUTE_RAYS);
    }
    imageStore(restir_images[rp.view], p, vec4(sum, 1.0));
}
