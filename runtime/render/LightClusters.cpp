#include "render/LightClusters.h"

#include <algorithm>
#include <cmath>

namespace lantern::render {

namespace {

constexpr uint32_t kTile = LANTERN_TILE_SIZE;
constexpr uint32_t kSlices = LANTERN_CLUSTER_SLICES;

// Screen tiles a sphere may touch: conservative, from its view-space box corners.
bool sphereTiles(const glm::vec3& center_view, float radius, const glm::mat4& proj,
                 const ClusterGrid& grid, ClusterFootprint* rect) {
    const uint32_t tx = grid.tiles_x - 1, ty = grid.tiles_y - 1;
    if (center_view.z - radius > 0.0f) return false;  // entirely behind the camera
    if (center_view.z + radius > -1e-3f) {            // straddles the eye plane
        rect->x0 = 0, rect->y0 = 0, rect->x1 = tx, rect->y1 = ty;
        return true;
    }
    glm::vec2 lo(1e9f), hi(-1e9f);
    for (int i = 0; i < 8; ++i) {
        glm::vec3 corner =
            center_view + radius * glm::vec3((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
        corner.z = std::min(corner.z, -1e-3f);
        const glm::vec4 clip = proj * glm::vec4(corner, 1.0f);
        const glm::vec2 ndc = glm::vec2(clip) / clip.w;
        lo = glm::min(lo, ndc);
        hi = glm::max(hi, ndc);
    }
    if (hi.x < -1.0f || hi.y < -1.0f || lo.x > 1.0f || lo.y > 1.0f) return false;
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
                                 ClusterOutput& out) {
    ClusterStats stats;
    const uint32_t clusters = grid.clusters();
    uint32_t* headers = out.headers + size_t(first_cluster) * 2;
    const uint32_t room = out.capacity - std::min(out.capacity, out.used);
    if (reference) {
        // Every light everywhere, one shared list: the brute-force image.
        const uint32_t n = std::min<uint32_t>(uint32_t(lights.size()), room);
        for (uint32_t i = 0; i < n; ++i) out.indices[out.used + i] = i;
        for (uint32_t c = 0; c < clusters; ++c) {
            headers[c * 2] = out.used;
            headers[c * 2 + 1] = n;
        }
        out.dropped += uint64_t(lights.size() - n) * clusters;
        out.used += n;
        stats = {n, n * clusters, n};
        return stats;
    }
    std::vector<ClusterFootprint>& prints = out.footprints;
    std::vector<uint32_t>& counts = out.counts;
    prints.assign(lights.size(), ClusterFootprint{});  // empty unless set below
    counts.assign(clusters, 0);
    for (size_t i = 0; i < lights.size(); ++i) {
        const glm::vec3 c = glm::vec3(view * glm::vec4(glm::vec3(lights[i].position_range), 1.0f));
        const float r = lights[i].position_range.w;
        ClusterFootprint f;
        if (!sphereTiles(c, r, proj, grid, &f)) continue;
        // A little slack around the slice edges: the shader's log2 may round otherwise.
        f.k0 = clusterSlice(std::max(-c.z - r, 0.0f) * 0.999f);
        f.k1 = clusterSlice((-c.z + r) * 1.001f);
        prints[i] = f;
        ++stats.lights_listed;
        for (uint32_t k = f.k0; k <= f.k1; ++k)
            for (uint32_t y = f.y0; y <= f.y1; ++y)
                for (uint32_t x = f.x0; x <= f.x1; ++x) ++counts[clusterOf(grid, x, y, k)];
    }
    uint64_t total = 0;
    for (uint32_t n : counts) total += n;
    // Past the room left, every cluster keeps an equal share of its brightest lights.
    uint32_t cap = total <= room ? UINT32_MAX : room / std::max(clusters, 1u);
    if (cap_per_cluster > 0) cap = std::min(cap, cap_per_cluster);
    uint32_t offset = out.used;
    for (uint32_t c = 0; c < clusters; ++c) {
        const uint32_t n = std::min(counts[c], cap);
        out.dropped += counts[c] - n;
        stats.entries += n;
        stats.max_per_cluster = std::max(stats.max_per_cluster, n);
        headers[c * 2] = offset;
        headers[c * 2 + 1] = 0;  // filled below, up to n
        counts[c] = n;
        offset += n;
    }
    for (size_t i = 0; i < lights.size(); ++i) {
        const ClusterFootprint& f = prints[i];
        for (uint32_t k = f.k0; k <= f.k1; ++k)
            for (uint32_t y = f.y0; y <= f.y1; ++y)
                for (uint32_t x = f.x0; x <= f.x1; ++x) {
                    const uint32_t cl = clusterOf(grid, x, y, k);
                    uint32_t& filled = headers[cl * 2 + 1];
                    if (filled < counts[cl]) out.indices[headers[cl * 2] + filled++] = uint32_t(i);
                }
    }
    out.used = offset;
    return stats;
}

}  // namespace lantern::render
