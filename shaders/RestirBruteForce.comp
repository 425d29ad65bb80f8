#version 460
#extension GL_GOOGLE_include_directive : require
// restir-di's brute-force reference (RenderToggles::restir_brute_force, tests): every light of
// the frame at every pixel, one shadow ray each, written where the ReSTIR image goes. No
// reservoirs, no randomness: what the ReSTIR estimator converges to.
#include "RestirCommon.glsl"

void main() {
    ivec2 p = LANTERN_PIXEL_ID;
    ViewGpu v = views[rp.view];
    if (p.x >= int(v.viewport.z) || p.y >= int(v.viewport.w)) return;
    Pixel px;
    vec3 sum = vec3(0.0);
    if (loadPixel(rp.view, p, px)) {
        for (uint i = 0u; i < frame.counts.x; ++i) {
            vec3 c = lightContribution(px, i);
            if (luminance(c) > 0.0 && visible(px, i)) sum += c;
        }
    }
    imageStore(restir_images[rp.view], p, vec4(sum, 1.0));
}
