// ClusterMath.h: the light-cluster test, one definition for the CPU build
// (runtime/render/LightClusters.cpp) and the compute build (shaders/Cluster*.comp), so the
// two cannot drift: which depth slice a distance falls in, a light's slab of a slice, the
// screen tiles of that slab, a tile's frame along its centre ray and the conservative
// sphere-froxel test in it.
// Contract: pure functions of plain values; written in the common subset of C++ (glm) and
// GLSL: no references (LANTERN_IN / LANTERN_OUT), no arrays, float literals with `f`.
// ClusterTileFrame and the other structs here never go into a GPU buffer (locals only);
// ClusterPush does, and has its static_assert.
#ifndef LANTERN_SHADERS_SHARED_CLUSTER_MATH_H
#define LANTERN_SHADERS_SHARED_CLUSTER_MATH_H

#include "shared/Gpu.h"

#ifdef __cplusplus
namespace lantern::gpu {
using vec3 = glm::vec3;
using uvec2 = glm::uvec2;
using glm::clamp;
using glm::cross;
using glm::dot;
using glm::exp2;
using glm::log2;
using glm::max;
using glm::min;
using glm::normalize;
using glm::sqrt;
#define LANTERN_FN inline
#define LANTERN_IN(type) const type&
#define LANTERN_OUT(type) type&
#else
#define LANTERN_FN
#define LANTERN_IN(type) type
#define LANTERN_OUT(type) out type
#endif

// The compute build's push constants (shaders/ClusterBuild.glsl): the view (its index into
// the views buffer), the frame's light count, the first word past every view's headers (where
// lists start), the buffer's size in words, the tests' cap per cluster (0: none) and, for
// ClusterLights.comp, whether it writes the lists (1) or counts them (0).
struct ClusterPush {
    uint view;
    uint light_count;
    uint list_start;
    uint capacity;
    uint cap_per_cluster;
    uint write;
    uint pad1;
    uint pad2;
};
LANTERN_GPU_SIZE(ClusterPush, 32);

// Words of the compute build's counter buffer: entries dropped for want of room, the longest
// list, then per view the entries allocated and the entries the lights asked for.
#define LANTERN_CLUSTER_DROPPED 0
#define LANTERN_CLUSTER_MAX 1
#define LANTERN_CLUSTER_ALLOCATED 2                     // + view
#define LANTERN_CLUSTER_WANTED (2 + LANTERN_MAX_VIEWS)  // + view
#define LANTERN_CLUSTER_COUNTER_WORDS (2 + 2 * LANTERN_MAX_VIEWS)
// Lights staged through shared memory per turn, and the tiles of one workgroup (8 x 8, one
// slice): a workgroup loads a light once for its 64 clusters.
#define LANTERN_CLUSTER_CHUNK 64
#define LANTERN_CLUSTER_GROUP 8

LANTERN_FN float clusterSliceScale() {
    return float(LANTERN_CLUSTER_SLICES - 2) /
           log2(float(LANTERN_CLUSTER_FAR) / float(LANTERN_CLUSTER_NEAR));
}

// The depth slice of a view-space distance (metres along -z), as Lighting.glsl's clusterAt.
LANTERN_FN uint clusterSlice(float depth) {
    if (!(depth >= float(LANTERN_CLUSTER_NEAR))) return 0u;
    const float s = log2(depth / float(LANTERN_CLUSTER_NEAR)) * clusterSliceScale();
    return min(1u + uint(s), uint(LANTERN_CLUSTER_SLICES - 1));
}

// Depth range of slice k in metres (the last one is open).
LANTERN_FN void clusterSliceBounds(uint k, LANTERN_OUT(float) near_depth,
                                   LANTERN_OUT(float) far_depth) {
    const float n = float(LANTERN_CLUSTER_NEAR);
    near_depth = k == 0u ? 0.0f : n * exp2(float(k - 1u) / clusterSliceScale());
    far_depth = k == 0u                                  ? n
                : k + 1u >= uint(LANTERN_CLUSTER_SLICES) ? 1e30f
                                                         : n * exp2(float(k) / clusterSliceScale());
}

// The slices a light's sphere (view-space centre c, radius r) may reach: [k0, k1].
LANTERN_FN void clusterLightSlices(LANTERN_IN(vec3) c, float r, LANTERN_OUT(uint) k0,
                                   LANTERN_OUT(uint) k1) {
    const float d = -c.z;
    k0 = clusterSlice(max(d - r, 0.0f) * 0.999f);
    k1 = clusterSlice((d + r) * 1.001f);
}

// The part of the sphere in slice k (one of those): view depths [z0, z1], false when it has
// none. The slices are widened a little: the shader's log2 may put a pixel at a slice edge
// into the neighbouring slice.
LANTERN_FN bool clusterLightSlab(LANTERN_IN(vec3) c, float r, uint k, LANTERN_OUT(float) z0,
                                 LANTERN_OUT(float) z1) {
    const float d = -c.z;
    clusterSliceBounds(k, z0, z1);
    z0 = max(z0 * 0.999f, d - r);
    z1 = min(z1 * 1.001f, d + r);
    return z1 >= z0;
}

// One of the four side planes of a projection in view space (i: left, right, bottom, top;
// xyz the unit normal pointing inside, w the offset).
LANTERN_FN vec4 clusterSidePlane(LANTERN_IN(mat4) proj, int i) {
    const vec4 r0 = vec4(proj[0][0], proj[1][0], proj[2][0], proj[3][0]);
    const vec4 r1 = vec4(proj[0][1], proj[1][1], proj[2][1], proj[3][1]);
    const vec4 r3 = vec4(proj[0][3], proj[1][3], proj[2][3], proj[3][3]);
    const vec4 p = i == 0 ? r3 + r0 : i == 1 ? r3 - r0 : i == 2 ? r3 + r1 : r3 - r1;
    return p / max(sqrt(dot(vec3(p), vec3(p))), 1e-20f);
}

// A light wholly outside one side plane reaches no cluster (most of the arena's lights are
// off screen in a view): dropped before its slices are projected.
LANTERN_FN bool clusterOutsidePlane(LANTERN_IN(vec4) p, LANTERN_IN(vec3) c, float r) {
    return dot(vec3(p), c) + p.w < -r * 1.001f - 1e-4f;
}

// Screen tiles that the part of a sphere between view depths z0 < z1 may touch (tiles_px:
// the view's pixels, tiles: its tiles across and down): conservative, from the corners of the
// box around that slab of the sphere (its widest cross-section inside the slab). rect: x0,
// y0, x1, y1. False when that part is off screen.
LANTERN_FN uint clusterNdcTile(float ndc, uint pixels, uint max_tile) {
    const float p = (clamp(ndc, -1.0f, 1.0f) * 0.5f + 0.5f) * float(pixels);
    return min(uint(p) / uint(LANTERN_TILE_SIZE), max_tile);
}

LANTERN_FN bool clusterSlabTiles(LANTERN_IN(vec3) c, float r, float z0, float z1,
                                 LANTERN_IN(mat4) proj, LANTERN_IN(uvec2) pixels,
                                 LANTERN_IN(uvec2) tiles, LANTERN_OUT(uvec4) rect) {
    const float d = -c.z;
    const float edge = d < z0 ? z0 : d > z1 ? z1 : d;
    const float rr = sqrt(max(r * r - (d - edge) * (d - edge), 0.0f));
    vec2 lo = vec2(1e9f), hi = vec2(-1e9f);
    for (int i = 0; i < 8; ++i) {
        const vec3 corner = vec3(c.x + ((i & 1) != 0 ? rr : -rr), c.y + ((i & 2) != 0 ? rr : -rr),
                                 -max((i & 4) != 0 ? z1 : z0, 1e-3f));
        const vec4 clip = proj * vec4(corner, 1.0f);
        const vec2 ndc = vec2(clip) / clip.w;
        lo = min(lo, ndc);
        hi = max(hi, ndc);
    }
    rect = uvec4(1u, 1u, 0u, 0u);
    if (hi.x < -1.0f || hi.y < -1.0f || lo.x > 1.0f || lo.y > 1.0f) return false;
    rect = uvec4(
        clusterNdcTile(lo.x, pixels.x, tiles.x - 1u), clusterNdcTile(lo.y, pixels.y, tiles.y - 1u),
        clusterNdcTile(hi.x, pixels.x, tiles.x - 1u), clusterNdcTile(hi.y, pixels.y, tiles.y - 1u));
    return true;
}

// One screen tile's frame along its centre ray (w) and the extent of its corner rays in it
// per unit of view distance: the box the froxel test scales by depth.
struct ClusterTileFrame {
    vec3 e1;
    vec3 e2;
    vec3 w;
    vec3 lo;
    vec3 hi;
};

LANTERN_FN vec3 clusterCornerRay(LANTERN_IN(mat4) proj, float nx, float ny) {
    return vec3((nx + proj[2][0]) / proj[0][0], (ny + proj[2][1]) / proj[1][1], -1.0f);
}

LANTERN_FN float clusterPixelNdc(uint pixel, uint pixels) {
    return float(min(pixel, pixels)) / float(pixels) * 2.0f - 1.0f;
}

// Tile (x, y)'s frame. Perspective only (a corner ray is ((ndc + P20) / P00, (ndc + P21) /
// P11, -1) per unit of view distance): false for other projections, which keep every tile of
// the rect.
LANTERN_FN bool clusterTileFrame(LANTERN_IN(mat4) proj, LANTERN_IN(uvec2) pixels, uint x, uint y,
                                 LANTERN_OUT(ClusterTileFrame) f) {
    f.e1 = vec3(0.0f);
    f.e2 = vec3(0.0f);
    f.w = vec3(0.0f);
    f.lo = vec3(1e30f);
    f.hi = vec3(-1e30f);
    if (proj[2][3] != -1.0f || proj[3][3] != 0.0f) return false;
    const uint tile = uint(LANTERN_TILE_SIZE);
    const float nx0 = clusterPixelNdc(x * tile, pixels.x);
    const float nx1 = clusterPixelNdc((x + 1u) * tile, pixels.x);
    const float ny0 = clusterPixelNdc(y * tile, pixels.y);
    const float ny1 = clusterPixelNdc((y + 1u) * tile, pixels.y);
    f.w = normalize(clusterCornerRay(proj, 0.5f * (nx0 + nx1), 0.5f * (ny0 + ny1)));
    f.e1 = normalize(cross(vec3(0.0f, 1.0f, 0.0f), f.w));
    f.e2 = cross(f.w, f.e1);
    for (int i = 0; i < 4; ++i) {
        const vec3 p = clusterCornerRay(proj, (i & 1) != 0 ? nx1 : nx0, (i & 2) != 0 ? ny1 : ny0);
        const vec3 q = vec3(dot(p, f.e1), dot(p, f.e2), dot(p, f.w));
        f.lo = min(f.lo, q);
        f.hi = max(f.hi, q);
    }
    return true;
}

// Whether a sphere (view-space centre c, radius r) reaches the froxel of a tile between view
// depths 0 <= z0 < z1. The slab's rect holds every tile of the box around the sphere's widest
// cross-section, so a round light's corner tiles are in it though no pixel of theirs is in
// reach, and each costs every pixel of its tile a loop turn. The test: the box around the
// froxel's 8 corners in the tile's frame (a view-aligned box of an off-axis froxel is as loose
// as the rect); the box holds the froxel, so a light that reaches any of its pixels is kept.
// The corners scale with depth, so the box is the tile's extent times z0 and z1.
LANTERN_FN bool clusterSphereReachesFroxel(LANTERN_IN(vec3) c, float r, float z0, float z1,
                                           LANTERN_IN(ClusterTileFrame) f) {
    const vec3 lo = min(f.lo * z0, f.lo * z1), hi = max(f.hi * z0, f.hi * z1);
    const vec3 cq = vec3(dot(c, f.e1), dot(c, f.e2), dot(c, f.w));
    const vec3 off = cq - clamp(cq, lo, hi);
    const float reach = r * 1.001f + 1e-4f;  // float slack: never drop a light on the boundary
    return dot(off, off) <= reach * reach;
}

#undef LANTERN_FN
#undef LANTERN_IN
#undef LANTERN_OUT
#ifdef __cplusplus
}  // namespace lantern::gpu
#endif

#endif  // LANTERN_SHADERS_SHARED_CLUSTER_MATH_H
