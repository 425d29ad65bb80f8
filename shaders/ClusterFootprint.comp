#version 460
#extension GL_GOOGLE_include_directive : require
// Compute light clusters, pass 1: one invocation per (light, slice) of one view finds the
// slab's tile rect (shared/ClusterMath.h, as LightClusters.cpp's forEachCluster does), so
// the per-cluster passes read a rect instead of projecting 8 corners per cluster and light.
#include "ClusterBuild.glsl"

layout(local_size_x = 64) in;

void main() {
    const uint slices = uint(LANTERN_CLUSTER_SLICES);
    const uint id = gl_GlobalInvocationID.x;
    if (id >= push.light_count * slices) return;
    const uint n = id / slices, k = id % slices;
    const ViewGpu v = views[push.view];
    const LightGpu light = lights[order[n]];
    const vec3 c = vec3(v.view * vec4(light.position_range.xyz, 1.0f));
    const float r = light.position_range.w;
    uvec4 rect = uvec4(1u, 1u, 0u, 0u);
    float z0 = 0.0f, z1 = 0.0f;
    bool in_view = -c.z + r > 0.0f;  // not entirely behind the camera
    for (int i = 0; i < 4 && in_view; ++i)
        in_view = !clusterOutsidePlane(clusterSidePlane(v.proj, i), c, r);
    uint k0 = 0u, k1 = 0u;
    clusterLightSlices(c, r, k0, k1);
    if (in_view && k >= k0 && k <= k1 && clusterLightSlab(c, r, k, z0, z1)) {
        const uvec2 pixels = uvec2(v.viewport.zw);
        if (!clusterSlabTiles(c, r, z0, z1, v.proj, pixels, v.tiles.xy, rect))
            rect = uvec4(1u, 1u, 0u, 0u);
    }
    footprints[footprintIndex(push.view, n, k)] =
        uvec4(rect.x | (rect.y << 16), rect.z | (rect.w << 16), floatBitsToUint(max(z0, 0.0f)),
              floatBitsToUint(z1));
}
