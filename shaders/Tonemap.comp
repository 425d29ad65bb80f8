#version 460
#extension GL_GOOGLE_include_directive : require
// Tonemap as compute (Renderer: GPUs, see DeferredLighting.comp for why): 0.30 ms per
// 1080p view as a full-screen triangle on the H200, 0.025 ms as compute.
#include "Tonemap.glsl"

layout(local_size_x = LANTERN_PASS_GROUP, local_size_y = LANTERN_PASS_GROUP) in;
// The view's 8-bit target: sRGB-encoded by tonemapPixel (storage images have no sRGB
// formats), then copied to the readback ring or blitted into a window as bytes.
layout(set = 1, binding = 0, rgba8) uniform writeonly image2D ldr;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= int(pc.view_rect.z) || p.y >= int(pc.view_rect.w)) return;
    imageStore(ldr, p, vec4(tonemapPixel(p), 1.0));
}
