#version 460
#extension GL_GOOGLE_include_directive : require
// Compute light clusters, passes 2 and 4: one invocation per cluster (8 x 8 tiles of one
// slice a workgroup) walks the lights brightest first, staged through shared memory 64 at a
// time, and keeps those whose slab rect holds its tile and whose sphere reaches its froxel
// (shared/ClusterMath.h). push.write 0: counts them (counts[], and the view's total in
// counters); 1: writes the first `count` of them (ClusterAlloc.comp's header) into
// the cluster's list, so a short list keeps the brightest, as the CPU build does.
#include "ClusterBuild.glsl"

layout(local_size_x = LANTERN_CLUSTER_GROUP, local_size_y = LANTERN_CLUSTER_GROUP) in;

shared vec4 s_sphere[LANTERN_CLUSTER_CHUNK];      // view-space centre, radius
shared uvec4 s_footprint[LANTERN_CLUSTER_CHUNK];  // footprints[] of this slice
shared uint s_index[LANTERN_CLUSTER_CHUNK];
shared uint s_total;

void main() {
    const ViewGpu v = views[push.view];
    const uint k = gl_WorkGroupID.z;
    const uint x = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y;
    const bool in_grid = x < v.tiles.x && y < v.tiles.y;
    const uint cluster = v.tiles.w + (k * v.tiles.y + y) * v.tiles.x + x;
    ClusterTileFrame frame;
    const bool perspective = clusterTileFrame(v.proj, uvec2(v.viewport.zw), x, y, frame);
    const bool write = push.write != 0u;
    const uint first = in_grid && write ? clusters[cluster * 2u] : 0u;
    const uint room = in_grid && write ? clusters[cluster * 2u + 1u] : 0u;
    if (gl_LocalInvocationIndex == 0u) s_total = 0u;
    barrier();
    uint found = 0u;
    const uint lane = gl_LocalInvocationIndex;
    for (uint base = 0u; base < push.light_count; base += uint(LANTERN_CLUSTER_CHUNK)) {
        barrier();  // the last chunk's readers are done
        const uint n = base + lane;
        if (lane < uint(LANTERN_CLUSTER_CHUNK) && n < push.light_count) {
            const uint i = order[n];
            const LightGpu light = lights[i];
            s_sphere[lane] = vec4(vec3(v.view * vec4(light.position_range.xyz, 1.0f)),
                                  light.position_range.w);
            s_footprint[lane] = footprints[footprintIndex(push.view, n, k)];
            s_index[lane] = i;
        }
        barrier();
        const uint chunk = min(uint(LANTERN_CLUSTER_CHUNK), push.light_count - base);
        for (uint j = 0u; j < chunk && in_grid; ++j) {
            const uvec4 f = s_footprint[j];
            if (x < (f.x & 0xffffu) || y < (f.x >> 16) || x > (f.y & 0xffffu) || y > (f.y >> 16))
                continue;
            const vec4 s = s_sphere[j];
            if (perspective && !clusterSphereReachesFroxel(s.xyz, s.w, uintBitsToFloat(f.z),
                                                           uintBitsToFloat(f.w), frame))
                continue;
            if (write && found < room) clusters[first + found] = s_index[j];
            ++found;
        }
    }
    if (write) return;
    if (in_grid) {
        counts[cluster] = found;
        atomicAdd(s_total, found);
    }
    barrier();
    if (gl_LocalInvocationIndex == 0u && s_total > 0u)
        atomicAdd(counters[LANTERN_CLUSTER_WANTED + push.view], s_total);
}
