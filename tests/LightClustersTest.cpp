// LightClusters (render/LightClusters.h) on the CPU: cluster lists hold indices into the
// caller's light order (ReSTIR keeps reservoirs by that index), brightest first by the
// importance order passed beside it, and a capped cluster keeps its brightest.
#include <doctest/doctest.h>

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
