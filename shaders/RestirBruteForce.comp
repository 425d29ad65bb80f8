#version 460
#extension GL_GOOGLE_include_directive : require
// restir-di's brute-force reference (RenderToggles::restir_brute_force, tests): every light of
// the frame at every pixel, one shadow ray each, and every emissive triangle with
// LANTERN_RESTIR_BRUTE_TRIANGLE_SAMPLES area samples (stratified 4 x 4, jittered per frame),
// a ray each, written where the ReSTIR image goes. No reservoirs: what the ReSTIR estimator
// converges to (exactly for point lights; for triangles its frames average to it). The
// LANTERN_RESTIR_BRUTE_* flags leave out the rays (unshadowed light), the point lights or the
// triangles.
#include "RestirCommon.glsl"

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[rp.view];
    if (p.x >= int(v.viewport.z) || p.y >= int(v.viewport.w)) return;
    Pixel px;
    vec3 sum = vec3(0.0);
    bool rays = (rp.flags & LANTERN_RESTIR_BRUTE_NO_VISIBILITY) == 0u;
    uint points = (rp.flags & LANTERN_RESTIR_BRUTE_NO_POINTS) != 0u ? 0u : frame.counts.x;
    uint triangles = (rp.flags & LANTERN_RESTIR_BRUTE_NO_TRIANGLES) != 0u ? 0u : rp.triangles;
    if (loadPixel(rp.view, p, px)) {
        for (uint i = 0u; i < points; ++i) {
            vec3 c = lightContribution(px, i, vec2(0.0));
            if (luminance(c) > 0.0 && (!rays || visible(px, i, vec2(0.0)))) sum += c;
        }
        seedRandom(p, 2u);
        const int kSide = 4;  // kSide² = LANTERN_RESTIR_BRUTE_TRIANGLE_SAMPLES
        for (uint t = 0u; t < triangles; ++t) {
            uint id = LANTERN_RESTIR_TRIANGLE_BIT | t;
            float area = emissive_triangles[t].p0_area.w;
            vec3 tri = vec3(0.0);
            for (int k = 0; k < kSide * kSide; ++k) {
                float u1 = (float(k / kSide) + random01()) / float(kSide);
                float u2 = (float(k % kSide) + random01()) / float(kSide);
                vec2 bary = uniformTriangleBary(u1, u2);
                vec3 c = lightContribution(px, id, bary);
                if (luminance(c) > 0.0 && (!rays || visible(px, id, bary))) tri += c;
            }
            sum += tri * (area / float(kSide * kSide));
        }
    }
    imageStore(restir_images[rp.view], p, vec4(sum, 1.0));
}
