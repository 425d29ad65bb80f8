#version 460
#extension GL_GOOGLE_include_directive : require
// The lighting pass as compute, one invocation per pixel (Renderer: GPUs). A data-centre
// GPU (H100, H200) runs pixel shaders on its few graphics-capable units only and compute
// on all of them: this pass took 2.3 ms per 1080p view as a full-screen triangle on the
// H200 and 0.14 ms as compute. On llvmpipe the full-screen triangle is ~10 % cheaper.
#include "DeferredLighting.glsl"

layout(local_size_x = LANTERN_PASS_GROUP, local_size_y = LANTERN_PASS_GROUP) in;
// The view's HDR target: its emissive (from the G-buffer pass) in, emissive + light out.
layout(set = 2, binding = 0, rgba16f) uniform image2D hdr;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ViewGpu v = views[draw.view];
    if (p.x >= int(v.viewport.z) || p.y >= int(v.viewport.w)) return;
    vec4 emissive = imageLoad(hdr, p);
    imageStore(hdr, p, vec4(emissive.rgb + shade(v, p), emissive.a));
}
