#include "render/LightClusters.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

namespace lantern::render {

namespace {

constexpr uint32_t kTile = LANTERN_TILE_SIZE;
constexpr uint32_t kSlices = LANTERN_CLUSTER_SLICES;

float sliceScale() {
    return float(kSlices - 2) / std::log2(float(LANTERN_CLUSTER_FAR) / float(LANTERN_CLUSTER_NEAR));
}

// Depth range of slice k in metres, as clusterSlice() cuts them (the last one is open).
void sliceBounds(uint32_t k, float* near_depth, float* far_depth) {
    const float n = float(LANTERN_CLUSTER_NEAR);
    *near_depth = k == 0 ? 0.0f : n * std::exp2(float(k - 1) / sliceScale());
    *far_depth = k == 0 ? n : k + 1 >= kSlices ? 1e30f : n * std::exp2(float(k) / sliceScale());
}

// Screen tiles that the part of a sphere between view depths z0 < z1 may touch:
// conservative, from the corners of the box around that slab of the sphere (its widest
// cross-section inside the slab). False when that part is off screen.
bool slabTiles(const glm::vec3& c, float r, float z0, float z1, const glm::mat4& proj,
               const ClusterGrid& grid, ClusterFootprint* rect) {
    const float d = -c.z;
    const float edge = d < z0 ? z0 : d > z1 ? z1 : d;
    const float rr = std::sqrt(std::max(r * r - (d - edge) * (d - edge), 0.0f));
    glm::vec2 lo(1e9f), hi(-1e9f);
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 corner(c.x + ((i & 1) ? rr : -rr), c.y + ((i & 2) ? rr : -rr),
                               -std::max((i & 4) ? z1 : z0, 1e-3f));
        const glm::vec4 clip = proj * glm::vec4(corner, 1.0f);
        const glm::vec2 ndc = glm::vec2(clip) / clip.w;
        lo = glm::min(lo, ndc);
        hi = glm::max(hi, ndc);
    }
    if (hi.x < -1.0f || hi.y < -1.0f || lo.x > 1.0f || lo.y > 1.0f) return false;
    const uint32_t tx = grid.tiles_x - 1, ty = grid.tiles_y - 1;
    auto toTile = [](float ndc, uint32_t pixels, uint32_t max_tile) {
        const float p = (std::clamp(ndc, -1.0f, 1.0f) * 0.5f + 0.5f) * float(pixels);
        return std::min(uint32_t(p) / kTile, max_tile);
    };
    rect->x0 = toTile(lo.x, grid.width, tx);
    rect->y0 = toTile(lo.y, grid.height, ty);
    rect->x1 = toTile(hi.x, grid.width, tx);
    rect->y1 = toTile(hi.y, grid.height, ty);
    return true;
}

// The tile frames of a view (ClusterTileFrame), for sphereReachesFroxel. Perspective only (a
// corner ray is ((ndc + P20) / P00, (ndc + P21) / P11, -1) per unit of view distance); other
// projections get none, and keep every tile of the rect.
void buildTileFrames(const glm::mat4& proj, const ClusterGrid& grid,
                     std::vector<ClusterTileFrame>& frames) {
    frames.clear();
    if (proj[2][3] != -1.0f || proj[3][3] != 0.0f) return;
    auto ray = [&](float nx, float ny) {
        return glm::vec3((nx + proj[2][0]) / proj[0][0], (ny + proj[2][1]) / proj[1][1], -1.0f);
    };
    auto ndc = [](uint32_t pixel, uint32_t pixels) {
        return float(std::min(pixel, pixels)) / float(pixels) * 2.0f - 1.0f;
    };
    frames.resize(size_t(grid.tiles_x) * grid.tiles_y);
    for (uint32_t y = 0; y < grid.tiles_y; ++y) {
        for (uint32_t x = 0; x < grid.tiles_x; ++x) {
            const float nx[2] = {ndc(x * kTile, grid.width), ndc((x + 1) * kTile, grid.width)};
            const float ny[2] = {ndc(y * kTile, grid.height), ndc((y + 1) * kTile, grid.height)};
            ClusterTileFrame& f = frames[size_t(y) * grid.tiles_x + x];
            f.w = glm::normalize(ray(0.5f * (nx[0] + nx[1]), 0.5f * (ny[0] + ny[1])));
            f.e1 = glm::normalize(glm::cross(glm::vec3(0.0f, 1.0f, 0.0f), f.w));
            f.e2 = glm::cross(f.w, f.e1);
            f.lo = glm::vec3(1e30f);
            f.hi = glm::vec3(-1e30f);
            for (int i = 0; i < 4; ++i) {
                const glm::vec3 p = ray(nx[i & 1], ny[(i >> 1) & 1]);
                const glm::vec3 q(glm::dot(p, f.e1), glm::dot(p, f.e2), glm::dot(p, f.w));
                f.lo = glm::min(f.lo, q);
                f.hi = glm::max(f.hi, q);
            }
        }
    }
}

// Whether a sphere (view-space centre c, radius r) reaches the froxel of a tile between
// view depths 0 <= z0 < z1. slabTiles' rect holds every tile of the box around the
// sphere's widest cross-section, so a round light's corner tiles are in it though no pixel
// of theirs is in reach, and each costs every pixel of its tile a loop turn (a SIMD lane
// that skips a light pays for it anyway on a CPU device). The test: the box around the
// froxel's 8 corners in the tile's frame (a view-aligned box of an off-axis froxel is as
// loose as the rect); the box holds the froxel, so a light that reaches any of its pixels
// is kept. The corners scale with depth, so the box is the tile's extent times z0 and z1.
bool sphereReachesFroxel(const glm::vec3& c, float r, float z0, float z1,
                         const ClusterTileFrame& f) {
    const glm::vec3 lo = glm::min(f.lo * z0, f.lo * z1), hi = glm::max(f.hi * z0, f.hi * z1);
    const glm::vec3 cq(glm::dot(c, f.e1), glm::dot(c, f.e2), glm::dot(c, f.w));
    const glm::vec3 off = cq - glm::clamp(cq, lo, hi);
    const float reach = r * 1.001f + 1e-4f;  // float slack: never drop a light on the boundary
    return glm::dot(off, off) <= reach * reach;
}

// Calls fn(x, y, k) once per cluster the light's sphere reaches: per depth slice, the
// tiles of the slab's rect whose froxel box the sphere touches. The slabs are widened a
// little: the shader's log2 may put a pixel at a slice edge into the neighbouring slice.
// The four side planes of a projection in view space (x, y, z: normal pointing inside,
// unit length; w: offset): a light wholly outside one reaches no cluster, and is dropped
// before its slices are projected (most of the arena's lights are off screen in a view).
struct SidePlanes {
    glm::vec4 planes[4];
};

SidePlanes sidePlanes(const glm::mat4& proj) {
    auto row = [&](int r) { return glm::vec4(proj[0][r], proj[1][r], proj[2][r], proj[3][r]); };
    const glm::vec4 r0 = row(0), r1 = row(1), r3 = row(3);
    SidePlanes s{{r3 + r0, r3 - r0, r3 + r1, r3 - r1}};
    for (glm::vec4& p : s.planes) p /= std::max(glm::length(glm::vec3(p)), 1e-20f);
    return s;
}

bool outsideSides(const SidePlanes& s, const glm::vec3& c, float r) {
    for (const glm::vec4& p : s.planes) {
        if (glm::dot(glm::vec3(p), c) + p.w < -r * 1.001f - 1e-4f) return true;
    }
    return false;
}

template <class Fn>
void forEachCluster(const gpu::LightGpu& light, const glm::mat4& view, const glm::mat4& proj,
                    const ClusterGrid& grid, const std::vector<ClusterTileFrame>& frames,
                    const SidePlanes& sides, Fn&& fn) {
    const glm::vec3 c = glm::vec3(view * glm::vec4(glm::vec3(light.position_range), 1.0f));
    const float r = light.position_range.w;
    const float d = -c.z;
    if (d + r <= 0.0f) return;  // entirely behind the camera
    if (outsideSides(sides, c, r)) return;
    const uint32_t k0 = clusterSlice(std::max(d - r, 0.0f) * 0.999f);
    const uint32_t k1 = clusterSlice((d + r) * 1.001f);
    for (uint32_t k = k0; k <= k1; ++k) {
        float z0 = 0.0f, z1 = 0.0f;
        sliceBounds(k, &z0, &z1);
        z0 = std::max(z0 * 0.999f, d - r);
        z1 = std::min(z1 * 1.001f, d + r);
        if (z1 < z0) continue;
        ClusterFootprint f;
        if (!slabTiles(c, r, z0, z1, proj, grid, &f)) continue;
        for (uint32_t y = f.y0; y <= f.y1; ++y)
            for (uint32_t x = f.x0; x <= f.x1; ++x)
                if (frames.empty() || sphereReachesFroxel(c, r, std::max(z0, 0.0f), z1,
                                                          frames[size_t(y) * grid.tiles_x + x]))
                    fn(x, y, k);
    }
}

uint32_t clusterOf(const ClusterGrid& grid, uint32_t x, uint32_t y, uint32_t k) {
    return (k * grid.tiles_y + y) * grid.tiles_x + x;
}

}  // namespace

ClusterGrid clusterGrid(uint32_t width, uint32_t height) {
    return {width, height, (width + kTile - 1) / kTile, (height + kTile - 1) / kTile};
}

uint32_t clusterSlice(float depth) {
    if (!(depth >= float(LANTERN_CLUSTER_NEAR))) return 0;
    const float scale =
        float(kSlices - 2) / std::log2(float(LANTERN_CLUSTER_FAR) / float(LANTERN_CLUSTER_NEAR));
    const float s = std::log2(depth / float(LANTERN_CLUSTER_NEAR)) * scale;
    return std::min(1u + uint32_t(s), kSlices - 1);
}

ClusterStats cullLightsClustered(const std::vector<gpu::LightGpu>& lights, const glm::mat4& view,
                                 const glm::mat4& proj, const ClusterGrid& grid,
                                 uint32_t first_cluster, bool reference, uint32_t cap_per_cluster,
                                 ClusterOutput& out, std::span<const uint32_t> order) {
    assert(order.empty() || order.size() == lights.size());
    auto at = [&](size_t k) { return order.empty() ? uint32_t(k) : order[k]; };
    ClusterStats stats;
    const uint32_t clusters = grid.clusters();
    uint32_t* headers = out.headers + size_t(first_cluster) * 2;
    const uint32_t room = out.capacity - std::min(out.capacity, out.used);
    if (reference) {
        // Every light everywhere, one shared list: the brute-force image.
        const uint32_t n = std::min<uint32_t>(uint32_t(lights.size()), room);
        for (uint32_t i = 0; i < n; ++i) out.indices[out.used + i] = at(i);
        for (uint32_t c = 0; c < clusters; ++c) {
            headers[c * 2] = out.used;
            headers[c * 2 + 1] = n;
        }
        out.dropped += uint64_t(lights.size() - n) * clusters;
        out.used += n;
        stats = {n, n * clusters, n};
        return stats;
    }
    std::vector<uint32_t>& counts = out.counts;
    counts.assign(clusters, 0);
    // The clusters of each light, found once: light n's are hits[hit_ends[n-1], hit_ends[n]).
    buildTileFrames(proj, grid, out.tile_frames);
    const SidePlanes sides = sidePlanes(proj);
    out.hits.clear();
    out.hit_ends.resize(lights.size());
    for (size_t n = 0; n < lights.size(); ++n) {
        const size_t before = out.hits.size();
        forEachCluster(lights[at(n)], view, proj, grid, out.tile_frames, sides,
                       [&](uint32_t x, uint32_t y, uint32_t k) {
                           const uint32_t cl = clusterOf(grid, x, y, k);
                           out.hits.push_back(cl);
                           ++counts[cl];
                       });
        out.hit_ends[n] = uint32_t(out.hits.size());
        stats.lights_listed += out.hits.size() > before ? 1 : 0;
    }
    uint64_t total = 0;
    for (uint32_t n : counts) total += n;
    // Past the room left, every cluster keeps an equal share of its brightest lights.
    uint32_t cap = total <= room ? UINT32_MAX : room / std::max(clusters, 1u);
    if (cap_per_cluster > 0) cap = std::min(cap, cap_per_cluster);
    std::vector<uint32_t>& starts = out.starts;
    starts.resize(clusters);
    std::vector<uint32_t>& staged_headers = out.staged_headers;
    staged_headers.resize(size_t(clusters) * 2);
    uint32_t offset = 0;  // into this view's lists; out.used on in `indices`
    for (uint32_t c = 0; c < clusters; ++c) {
        const uint32_t n = std::min(counts[c], cap);
        out.dropped += counts[c] - n;
        stats.entries += n;
        stats.max_per_cluster = std::max(stats.max_per_cluster, n);
        starts[c] = offset;
        staged_headers[c * 2] = out.used + offset;
        staged_headers[c * 2 + 1] = n;
        counts[c] = n;  // from here: the room left in the cluster's list
        offset += n;
    }
    std::vector<uint32_t>& staged = out.staged_indices;
    staged.resize(offset);
    for (size_t n = 0; n < lights.size(); ++n) {
        const uint32_t i = at(n);
        for (uint32_t h = n == 0 ? 0 : out.hit_ends[n - 1]; h < out.hit_ends[n]; ++h) {
            const uint32_t cl = out.hits[h];
            if (counts[cl] == 0) continue;
            --counts[cl];
            staged[starts[cl]++] = i;
        }
    }
    // An empty vector's data() may be null, which memcpy must not get even for 0 bytes.
    if (!staged_headers.empty())
        std::memcpy(headers, staged_headers.data(), staged_headers.size() * sizeof(uint32_t));
    if (!staged.empty())
        std::memcpy(out.indices + out.used, staged.data(), staged.size() * sizeof(uint32_t));
    offset += out.used;
    out.used = offset;
    return stats;
}

}  // namespace lantern::render
