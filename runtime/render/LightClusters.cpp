#include "render/LightClusters.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include "shared/ClusterMath.h"

namespace lantern::render {

namespace {

// The test math is shaders/shared/ClusterMath.h's, shared with the compute build.
using gpu::ClusterTileFrame;

void buildTileFrames(const glm::mat4& proj, const ClusterGrid& grid,
                     std::vector<ClusterTileFrame>& frames) {
    frames.clear();
    if (proj[2][3] != -1.0f || proj[3][3] != 0.0f) return;
    frames.resize(size_t(grid.tiles_x) * grid.tiles_y);
    const glm::uvec2 pixels(grid.width, grid.height);
    for (uint32_t y = 0; y < grid.tiles_y; ++y)
        for (uint32_t x = 0; x < grid.tiles_x; ++x)
            gpu::clusterTileFrame(proj, pixels, x, y, frames[size_t(y) * grid.tiles_x + x]);
}

struct SidePlanes {
    glm::vec4 planes[4];
};

SidePlanes sidePlanes(const glm::mat4& proj) {
    SidePlanes s;
    for (int i = 0; i < 4; ++i) s.planes[i] = gpu::clusterSidePlane(proj, i);
    return s;
}

bool outsideSides(const SidePlanes& s, const glm::vec3& c, float r) {
    for (const glm::vec4& p : s.planes)
        if (gpu::clusterOutsidePlane(p, c, r)) return true;
    return false;
}

// Calls fn(x, y, k) once per cluster the light's sphere reaches: per depth slice, the
// tiles of the slab's rect whose froxel box the sphere touches.
// Flattened: the shared test functions have external linkage (inline, in a header) and GCC
// left the froxel test out of line in the tile loop (+7 % on the build); with every call
// inlined, glm's matrix product too, it is 0.26 ms for 500 lights at 640x360, was 0.42.
template <class Fn>
[[gnu::flatten]] void forEachCluster(const gpu::LightGpu& light, const glm::mat4& view,
                                     const glm::mat4& proj, const ClusterGrid& grid,
                                     const std::vector<ClusterTileFrame>& frames,
                                     const SidePlanes& sides, Fn&& fn) {
    const glm::vec3 c = glm::vec3(view * glm::vec4(glm::vec3(light.position_range), 1.0f));
    const float r = light.position_range.w;
    if (-c.z + r <= 0.0f) return;  // entirely behind the camera
    if (outsideSides(sides, c, r)) return;
    uint32_t k0 = 0, k1 = 0;
    gpu::clusterLightSlices(c, r, k0, k1);
    const glm::uvec2 pixels(grid.width, grid.height), tiles(grid.tiles_x, grid.tiles_y);
    for (uint32_t k = k0; k <= k1; ++k) {
        float z0 = 0.0f, z1 = 0.0f;
        if (!gpu::clusterLightSlab(c, r, k, z0, z1)) continue;
        glm::uvec4 f;
        if (!gpu::clusterSlabTiles(c, r, z0, z1, proj, pixels, tiles, f)) continue;
        for (uint32_t y = f.y; y <= f.w; ++y)
            for (uint32_t x = f.x; x <= f.z; ++x)
                if (frames.empty() ||
                    gpu::clusterSphereReachesFroxel(c, r, std::max(z0, 0.0f), z1,
                                                    frames[size_t(y) * grid.tiles_x + x]))
                    fn(x, y, k);
    }
}

uint32_t clusterOf(const ClusterGrid& grid, uint32_t x, uint32_t y, uint32_t k) {
    return (k * grid.tiles_y + y) * grid.tiles_x + x;
}

}  // namespace

ClusterGrid clusterGrid(uint32_t width, uint32_t height) {
    return {width, height, (width + LANTERN_TILE_SIZE - 1) / LANTERN_TILE_SIZE,
            (height + LANTERN_TILE_SIZE - 1) / LANTERN_TILE_SIZE};
}

uint32_t clusterSlice(float depth) {
    return gpu::clusterSlice(depth);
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
