#version 460
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_ray_query : require
// rt-shadows by ray query: one invocation per pixel of one view writes its shadow mask.
#define LANTERN_RT_SHADER
#include "Common.glsl"
#include "Pbr.glsl"
#include "Lighting.glsl"
#include "Gbuffer.glsl"
#include "RtAlpha.glsl"

layout(local_size_x = LANTERN_RT_GROUP, local_size_y = LANTERN_RT_GROUP) in;
layout(set = 2, binding = 0) uniform accelerationStructureEXT tlas;

#include "RtOccluded.glsl"
#include "RtShadow.glsl"

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ViewGpu v = views[draw.view];
    if (p.x >= int(v.viewport.z) || p.y >= int(v.viewport.w)) return;
    imageStore(shadow_masks[draw.view], p, shadowMask(draw.view, p));
}
