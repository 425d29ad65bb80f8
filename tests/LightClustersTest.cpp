// LightClusters (render/LightClusters.h) on the CPU: cluster lists hold indices into the
// caller's light order (ReSTIR keeps reservoirs by that index), brightest first by the
// importance order passed beside it, and a capped cluster keeps its brightest.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "render/LightClusters.h"

using namespace lantern;
using namespace lantern::render;

namespace {

// Lights at one point 5 m in front of a camera at the origin looking down -z.
std::vector<gpu::LightGpu> lightsAtOnePoint(const std::vector<float>& intensities) {
    std::vector<gpu::LightGpu> lights;
    for (float i : intensities) {
        gpu::LightGpu l{};
        l.position_range = glm::vec4(0.0f, 0.0f, -5.0f, 1.0f);
        l.color_intensity = glm::vec4(1.0f, 1.0f, 1.0f, i);
        l.direction_type = glm::vec4(0.0f, 0.0f, -1.0f, float(LANTERN_LIGHT_POINT));
        lights.push_back(l);
    }
    return lights;
}

// The list of the cluster that holds the point (0, 0, -5), seen by a 64x64 view.
std::vector<uint32_t> listAtPoint(const std::vector<gpu::LightGpu>& lights,
                                  std::span<const uint32_t> order, uint32_t cap) {
    const ClusterGrid grid = clusterGrid(64, 64);
    std::vector<uint32_t> buffer(grid.clusters() * 2 + 4096, 0);
    ClusterOutput out;
    out.headers = buffer.data();
    out.indices = buffer.data();
    out.capacity = uint32_t(buffer.size());
    out.used = grid.clusters() * 2;
    const glm::mat4 view(1.0f);
    const glm::mat4 proj = glm::perspective(glm::radians(60.0f), 1.0f, 0.1f, 100.0f);
    cullLightsClustered(lights, view, proj, grid, 0, false, cap, out, order);
    const uint32_t tx = grid.tiles_x / 2, ty = grid.tiles_y / 2, k = clusterSlice(5.0f);
    const uint32_t c = (k * grid.tiles_y + ty) * grid.tiles_x + tx;
    return {buffer.begin() + buffer[c * 2], buffer.begin() + buffer[c * 2] + buffer[c * 2 + 1]};
}

}  // namespace

TEST_CASE("light clusters: lists index the caller's order, brightest first by the given order") {
    const auto lights = lightsAtOnePoint({1.0f, 5.0f, 3.0f});
    const std::vector<uint32_t> brightest_first = {1, 2, 0};
    CHECK(listAtPoint(lights, brightest_first, 0) == std::vector<uint32_t>{1, 2, 0});
    CHECK(listAtPoint(lights, {}, 0) == std::vector<uint32_t>{0, 1, 2});  // as given
    // A capped cluster keeps its brightest, named by the caller's index.
    CHECK(listAtPoint(lights, brightest_first, 1) == std::vector<uint32_t>{1});
    CHECK(listAtPoint(lights, brightest_first, 2) == std::vector<uint32_t>{1, 2});
}

namespace {

// A 640x360 view as the renderer projects it (Vulkan's y down), at the origin looking -z.
glm::mat4 viewProjection() {
    glm::mat4 proj = glm::perspective(glm::radians(60.0f), 640.0f / 360.0f, 0.1f, 200.0f);
    proj[1][1] *= -1.0f;
    return proj;
}

struct Listed {
    ClusterGrid grid = clusterGrid(640, 360);
    std::vector<uint32_t> buffer;
    ClusterStats stats;
    std::vector<uint32_t> list(uint32_t tx, uint32_t ty, uint32_t k) const {
        const uint32_t c = (k * grid.tiles_y + ty) * grid.tiles_x + tx;
        return {buffer.begin() + buffer[c * 2], buffer.begin() + buffer[c * 2] + buffer[c * 2 + 1]};
    }
    bool holds(uint32_t tx, uint32_t ty, uint32_t k, uint32_t light) const {
        const auto l = list(tx, ty, k);
        return std::find(l.begin(), l.end(), light) != l.end();
    }
};

Listed cull(const std::vector<gpu::LightGpu>& lights) {
    Listed out;
    out.buffer.assign(out.grid.clusters() * 2 + 400000, 0);
    ClusterOutput o;
    o.headers = out.buffer.data();
    o.indices = out.buffer.data();
    o.capacity = uint32_t(out.buffer.size());
    o.used = out.grid.clusters() * 2;
    out.stats =
        cullLightsClustered(lights, glm::mat4(1.0f), viewProjection(), out.grid, 0, false, 0, o);
    REQUIRE(o.dropped == 0);
    return out;
}

gpu::LightGpu pointLight(glm::vec3 p, float range) {
    gpu::LightGpu l{};
    l.position_range = glm::vec4(p, range);
    l.color_intensity = glm::vec4(1.0f);
    l.direction_type = glm::vec4(0.0f, 0.0f, -1.0f, float(LANTERN_LIGHT_POINT));
    return l;
}

// The view-space point seen at pixel centre (px, py) at view distance d.
glm::vec3 pointAt(uint32_t px, uint32_t py, float d) {
    const glm::mat4 proj = viewProjection();
    const float nx = (float(px) + 0.5f) / 640.0f * 2.0f - 1.0f;
    const float ny = (float(py) + 0.5f) / 360.0f * 2.0f - 1.0f;
    return {d * nx / proj[0][0], d * ny / proj[1][1], -d};
}

}  // namespace

TEST_CASE("light clusters: every light that reaches a pixel's surface point is in its cluster") {
    // Lights of many sizes and depths (fireflies to lanterns), then points on pixel rays
    // at every depth: a point a light reaches must find the light in its pixel's cluster,
    // which is the shader's lookup (tile of the pixel, slice of the depth).
    uint64_t state = 7;
    auto next = [&] {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return float((state >> 40) & 0xffffff) / float(0x1000000);
    };
    std::vector<gpu::LightGpu> lights;
    for (int i = 0; i < 120; ++i) {
        const float d = 0.2f + next() * 60.0f;
        const glm::vec3 p = pointAt(uint32_t(next() * 640), uint32_t(next() * 360), d);
        lights.push_back(
            pointLight(p + glm::vec3(next() - 0.5f, next() - 0.5f, 0.0f), 0.3f + next() * 8.0f));
    }
    const Listed listed = cull(lights);
    uint32_t reached = 0;
    for (int s = 0; s < 40000; ++s) {
        const uint32_t px = uint32_t(next() * 640), py = uint32_t(next() * 360);
        const float d = 0.05f + next() * next() * 70.0f;
        const glm::vec3 q = pointAt(px, py, d);
        for (uint32_t i = 0; i < lights.size(); ++i) {
            const glm::vec3 to = glm::vec3(lights[i].position_range) - q;
            const float r = lights[i].position_range.w;
            if (glm::dot(to, to) >= r * r) continue;
            ++reached;
            INFO("pixel " << px << "," << py << " depth " << d << " light " << i);
            REQUIRE(
                listed.holds(px / LANTERN_TILE_SIZE, py / LANTERN_TILE_SIZE, clusterSlice(d), i));
        }
    }
    CHECK(reached > 1000);  // the sampling did test lights
}

TEST_CASE("light clusters: a light is listed only where its sphere comes near the froxel") {
    // The rect of a round light's slab holds corner tiles its sphere does not reach: each
    // listed cluster's froxel, sampled on a 2-pixel grid of rays and fine depth steps
    // within its slice, must come within the range (plus the sampling's spacing).
    const std::vector<gpu::LightGpu> lights = {
        pointLight({1.0f, 0.5f, -10.0f}, 2.5f), pointLight({-4.0f, -1.0f, -15.0f}, 5.0f),
        pointLight({0.0f, 0.0f, -30.0f}, 8.0f), pointLight({2.0f, 1.0f, -6.0f}, 2.0f)};
    for (uint32_t i = 0; i < lights.size(); ++i) {
        const Listed listed = cull({lights[i]});
        const glm::vec3 c(lights[i].position_range);
        const float r = lights[i].position_range.w;
        uint32_t clusters = 0, far_ones = 0;
        for (uint32_t k = 0; k < LANTERN_CLUSTER_SLICES; ++k)
            for (uint32_t ty = 0; ty < listed.grid.tiles_y; ++ty)
                for (uint32_t tx = 0; tx < listed.grid.tiles_x; ++tx) {
                    if (!listed.holds(tx, ty, k, 0)) continue;
                    ++clusters;
                    float nearest = 1e30f;
                    for (uint32_t py = ty * 32; py < std::min(ty * 32 + 32, 360u); py += 2)
                        for (uint32_t px = tx * 32; px < tx * 32 + 32; px += 2)
                            for (int s = 0; s <= 200; ++s) {
                                const float d = -c.z - r + 2.0f * r * float(s) / 200.0f;
                                if (d <= 0.0f || clusterSlice(d) != k) continue;
                                nearest = std::min(nearest, glm::length(pointAt(px, py, d) - c));
                            }
                    // Slack: the sampling's spacing, and the test's box is the froxel's
                    // widest cross-section along its ray (a sixth of a tile at its depth).
                    const float tile = 32.0f * 2.0f * -c.z * std::tan(glm::radians(30.0f)) / 360.0f;
                    if (nearest > r * 1.02f + tile / 6.0f + 0.1f) ++far_ones;
                }
        INFO("light " << i << ": " << far_ones << " of " << clusters
                      << " listed clusters out of its reach");
        CHECK(clusters > 0);
        CHECK(far_ones == 0);
    }
}
