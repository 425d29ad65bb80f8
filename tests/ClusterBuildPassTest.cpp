// ClusterBuildPass (render/ClusterBuildPass.h), the compute light-cluster build, on the real
// device (lavapipe here), against the CPU build (LightClusters.h) on the same lights and
// views: the same lights in every cluster in the same order, the same entries, longest
// list and dropped count, also when the shared index buffer runs out.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "render/ClusterBuildPass.h"
#include "render/LightClusters.h"
#include "vk/Barriers.h"
#include "vk/Commands.h"
#include "vk/Device.h"

using namespace lantern;
using namespace lantern::render;

namespace {

struct TestView {
    glm::mat4 view{1.0f}, proj{1.0f};
    ClusterGrid grid;
};

// Two views of different sizes and cameras, as the renderer projects them (y down).
std::vector<TestView> testViews() {
    std::vector<TestView> views(2);
    views[0].view = glm::lookAt(glm::vec3(0, 2, 8), glm::vec3(0, 1, -10), glm::vec3(0, 1, 0));
    views[0].proj = glm::perspective(glm::radians(60.0f), 640.0f / 360.0f, 0.1f, 200.0f);
    views[0].grid = clusterGrid(640, 360);
    views[1].view = glm::lookAt(glm::vec3(-6, 5, -4), glm::vec3(3, 0, -20), glm::vec3(0, 1, 0));
    views[1].proj = glm::perspective(glm::radians(75.0f), 300.0f / 200.0f, 0.05f, 150.0f);
    views[1].grid = clusterGrid(300, 200);
    for (TestView& v : views) v.proj[1][1] *= -1.0f;
    return views;
}

// Lights strewn through the scene in front of both cameras (some behind them, some
// far away), of many sizes and brightnesses; `order` brightest first.
std::vector<gpu::LightGpu> testLights(uint32_t n, std::vector<uint32_t>& order) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> x(-30.0f, 30.0f), y(-2.0f, 12.0f), z(-90.0f, 12.0f);
    std::uniform_real_distribution<float> range(0.3f, 9.0f), intensity(0.1f, 50.0f);
    std::vector<gpu::LightGpu> lights(n);
    for (gpu::LightGpu& l : lights) {
        l.position_range = glm::vec4(x(rng), y(rng), z(rng), range(rng));
        l.color_intensity = glm::vec4(1.0f, 0.8f, 0.5f, intensity(rng));
        l.direction_type = glm::vec4(0.0f, -1.0f, 0.0f, float(LANTERN_LIGHT_POINT));
    }
    order.resize(n);
    for (uint32_t i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return lights[a].color_intensity.w > lights[b].color_intensity.w;
    });
    return lights;
}

struct Built {
    std::vector<uint32_t> words;  // headers of every view, then lists
    uint64_t entries = 0, dropped = 0;
    uint32_t max_per_cluster = 0;
};

uint32_t headerWords(const std::vector<TestView>& views) {
    uint32_t n = 0;
    for (const TestView& v : views) n += 2 * v.grid.clusters();
    return n;
}

Built buildOnCpu(const std::vector<gpu::LightGpu>& lights, const std::vector<uint32_t>& order,
                 const std::vector<TestView>& views, uint32_t words) {
    Built b;
    b.words.assign(words, 0);
    ClusterOutput out;
    out.headers = b.words.data();
    out.indices = b.words.data();
    out.capacity = words;
    out.used = headerWords(views);
    uint32_t first = 0;
    for (const TestView& v : views) {
        const ClusterStats s =
            cullLightsClustered(lights, v.view, v.proj, v.grid, first, false, 0, out, order);
        b.entries += s.entries;
        b.max_per_cluster = std::max(b.max_per_cluster, s.max_per_cluster);
        first += v.grid.clusters();
    }
    b.dropped = out.dropped;
    return b;
}

Built buildOnGpu(const vk::Device& device, const std::vector<gpu::LightGpu>& lights,
                 const std::vector<uint32_t>& order, const std::vector<TestView>& views,
                 uint32_t words) {
    const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    vk::Buffer view_buffer(device,
                           {sizeof(gpu::ViewGpu) * views.size(), storage, vk::MemoryUse::Upload});
    vk::Buffer light_buffer(device, {sizeof(gpu::LightGpu) * std::max<size_t>(lights.size(), 1),
                                     storage, vk::MemoryUse::Upload});
    vk::Buffer clusters(device, {sizeof(uint32_t) * words, storage, vk::MemoryUse::Upload});
    std::memset(clusters.mapped(), 0xff, sizeof(uint32_t) * words);  // nothing left unwritten
    auto* gv = static_cast<gpu::ViewGpu*>(view_buffer.mapped());
    uint32_t first = 0;
    std::vector<ClusterGrid> grids;
    for (size_t i = 0; i < views.size(); ++i) {
        gpu::ViewGpu g{};
        g.view = views[i].view;
        g.proj = views[i].proj;
        g.viewport = glm::vec4(0, 0, views[i].grid.width, views[i].grid.height);
        g.tiles = glm::uvec4(views[i].grid.tiles_x, views[i].grid.tiles_y, 0, first);
        gv[i] = g;
        first += views[i].grid.clusters();
        grids.push_back(views[i].grid);
    }
    if (!lights.empty())
        std::memcpy(light_buffer.mapped(), lights.data(), lights.size() * sizeof(gpu::LightGpu));
    ClusterBuildDesc desc;
    desc.max_views = uint32_t(views.size());
    desc.max_lights = uint32_t(lights.size());
    desc.max_clusters = first;
    desc.views = {view_buffer.handle()};
    desc.lights = {light_buffer.handle()};
    desc.clusters = {clusters.handle()};
    ClusterBuildPass pass(device, desc);
    ClusterBuildFrame frame;
    frame.order = order;
    frame.grids = grids;
    frame.list_start = headerWords(views);
    frame.capacity = words;
    frame.readers = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    vk::ImmediateCommands commands(device);
    commands.run([&](VkCommandBuffer cmd) {
        pass.record(cmd, frame);
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                          VK_ACCESS_2_HOST_READ_BIT);
    });
    Built b;
    const auto* w = static_cast<const uint32_t*>(clusters.mapped());
    b.words.assign(w, w + words);
    const ClusterBuildStats s = pass.stats(0);
    b.entries = s.entries;
    b.dropped = s.dropped;
    b.max_per_cluster = s.max_per_cluster;
    return b;
}

std::vector<uint32_t> listOf(const Built& b, uint32_t cluster) {
    const uint32_t offset = b.words[cluster * 2], count = b.words[cluster * 2 + 1];
    REQUIRE(size_t(offset) + count <= b.words.size());
    return {b.words.begin() + offset, b.words.begin() + offset + count};
}

struct Agreement {
    uint32_t clusters = 0, differing = 0;
};

Agreement compare(const Built& cpu, const Built& gpu, uint32_t clusters) {
    Agreement a;
    a.clusters = clusters;
    for (uint32_t c = 0; c < clusters; ++c) a.differing += listOf(cpu, c) != listOf(gpu, c);
    return a;
}

std::unique_ptr<vk::Device> testDevice() {
    vk::DeviceDesc desc;
    desc.validation = true;
    desc.quiet = true;
    auto device = vk::Device::create(desc);
    REQUIRE_MESSAGE(device.ok(), (device.ok() ? "" : device.error()));
    return std::move(*device);
}

}  // namespace

TEST_CASE("light clusters: the compute build lists the CPU build's lights in its order") {
    auto device = testDevice();
    std::vector<uint32_t> order;
    const auto lights = testLights(300, order);
    const auto views = testViews();
    const uint32_t clusters = headerWords(views) / 2;
    const uint32_t words = headerWords(views) + 400000;
    const Built cpu = buildOnCpu(lights, order, views, words);
    const Built gpu = buildOnGpu(*device, lights, order, views, words);
    REQUIRE(cpu.entries > 10000);  // the lights do reach many clusters of both views
    CHECK(cpu.dropped == 0);
    CHECK(gpu.dropped == 0);
    const Agreement a = compare(cpu, gpu, clusters);
    INFO(a.differing << " of " << a.clusters << " clusters differ; entries cpu " << cpu.entries
                     << " gpu " << gpu.entries);
    CHECK(a.differing == 0);
    CHECK(gpu.entries == cpu.entries);
    CHECK(gpu.max_per_cluster == cpu.max_per_cluster);
    CHECK(device->validationMessageCount() == 0);

    // No lights: every cluster's list is empty, and written (not left as it was).
    const Built none = buildOnGpu(*device, {}, {}, views, words);
    for (uint32_t c = 0; c < clusters; ++c) CHECK(none.words[c * 2 + 1] == 0);
    CHECK(none.entries == 0);
}

TEST_CASE("light clusters: a full index buffer drops the faintest on the GPU too, counted") {
    auto device = testDevice();
    std::vector<uint32_t> order;
    const auto lights = testLights(300, order);
    const auto views = testViews();
    const uint32_t clusters = headerWords(views) / 2;
    const Built roomy = buildOnCpu(lights, order, views, headerWords(views) + 400000);
    // Room for the first view's lists and about half of the second's.
    const uint32_t words = headerWords(views) + uint32_t(roomy.entries * 3 / 4);
    const Built cpu = buildOnCpu(lights, order, views, words);
    const Built gpu = buildOnGpu(*device, lights, order, views, words);
    REQUIRE(cpu.dropped > 0);
    CHECK(gpu.dropped == cpu.dropped);
    CHECK(gpu.entries == cpu.entries);
    CHECK(gpu.entries + gpu.dropped == roomy.entries);  // nothing vanished uncounted
    const Agreement a = compare(cpu, gpu, clusters);
    INFO(a.differing << " of " << a.clusters << " clusters differ");
    CHECK(a.differing == 0);
    CHECK(device->validationMessageCount() == 0);
}
