// The compute light-cluster build's bindings (runtime/render/ClusterBuildPass.h), shared by
// ClusterFootprint.comp, ClusterLights.comp and ClusterAlloc.comp. The test math is
// shared/ClusterMath.h's, the CPU build's own.
#include "shared/Gpu.h"
#include "shared/ClusterMath.h"

layout(set = 0, binding = 0, std430) readonly buffer ViewBlock { ViewGpu views[]; };
layout(set = 0, binding = 1, std430) readonly buffer LightBlock { LightGpu lights[]; };
// The frame's light indices, brightest first (lists go in this order).
layout(set = 0, binding = 2, std430) readonly buffer OrderBlock { uint order[]; };
// (offset, count) per cluster of every view, then the lists (Common.glsl's ClusterBlock).
layout(set = 0, binding = 3, std430) buffer ClusterBlock { uint clusters[]; };
// Per view, per light (in order), per slice: the slab's tile rect packed as (x0 | y0 << 16,
// x1 | y1 << 16) and its depths [z0, z1] as float bits; an empty rect has x0 > x1.
layout(set = 0, binding = 4, std430) buffer FootprintBlock { uvec4 footprints[]; };
// Per cluster of every view: how many lights reach it.
layout(set = 0, binding = 5, std430) buffer CountBlock { uint counts[]; };
layout(set = 0, binding = 6, std430) buffer CounterBlock { uint counters[]; };
layout(push_constant) uniform PushBlock { ClusterPush push; };

uint footprintIndex(uint view, uint n, uint k) {
    return (view * push.light_count + n) * uint(LANTERN_CLUSTER_SLICES) + k;
}
