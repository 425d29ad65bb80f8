#version 460
#extension GL_GOOGLE_include_directive : require
// Compute light clusters, pass 3, once per view in view order: each cluster's list gets its
// range of the shared index buffer. The CPU build's rule: while the view's lights fit in the
// room left by the views before it, every cluster keeps all of its lights; past it every
// cluster keeps an equal share of its brightest, and the rest are counted as dropped. A
// workgroup sums its clusters in shared memory and takes one range with one atomic.
#include "ClusterBuild.glsl"

layout(local_size_x = 64) in;

shared uint s_total, s_base, s_max, s_dropped;

void main() {
    const ViewGpu v = views[push.view];
    const uint view_clusters = v.tiles.x * v.tiles.y * uint(LANTERN_CLUSTER_SLICES);
    const uint c = gl_GlobalInvocationID.x;
    if (gl_LocalInvocationIndex == 0u) {
        s_total = 0u;
        s_max = 0u;
        s_dropped = 0u;
    }
    barrier();
    uint start = push.list_start;  // past the lists of the views before this one
    for (uint u = 0u; u < push.view; ++u) start += counters[LANTERN_CLUSTER_ALLOCATED + u];
    const uint room = push.capacity - min(push.capacity, start);
    const uint wanted = counters[LANTERN_CLUSTER_WANTED + push.view];
    uint cap = wanted <= room ? 0xffffffffu : room / max(view_clusters, 1u);
    if (push.cap_per_cluster > 0u) cap = min(cap, push.cap_per_cluster);
    const uint count = c < view_clusters ? counts[v.tiles.w + c] : 0u;
    const uint kept = min(count, cap);
    const uint local = atomicAdd(s_total, kept);
    atomicMax(s_max, kept);
    atomicAdd(s_dropped, count - kept);
    barrier();
    if (gl_LocalInvocationIndex == 0u) {
        s_base = atomicAdd(counters[LANTERN_CLUSTER_ALLOCATED + push.view], s_total);
        atomicMax(counters[LANTERN_CLUSTER_MAX], s_max);
        atomicAdd(counters[LANTERN_CLUSTER_DROPPED], s_dropped);
    }
    barrier();
    if (c >= view_clusters) return;
    clusters[(v.tiles.w + c) * 2u] = start + s_base + local;
    clusters[(v.tiles.w + c) * 2u + 1u] = kept;
}
