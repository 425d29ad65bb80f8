// The multi-view renderer on the real device: views in one frame, validation,
// every sample model, and the program's start-up without a Vulkan loader.
#include <doctest/doctest.h>

#include <algorithm>
#include <set>

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "GpuTestUtil.h"
#include "image/ImageCompare.h"
#include "vk/Resources.h"

using namespace lantern;

namespace {

std::unique_ptr<session::RenderSession> makeSession(const session::RenderSessionDesc& desc) {
    auto session = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(session.ok(), (session.ok() ? "" : session.error()));
    return std::move(session.value());
}

}  // namespace

TEST_CASE("validation layer is really active: a known VUID is reported and counted") {
    auto session = makeSession(test::sessionDesc(test::samplePath("Box"), 1, 64, 64));
    auto& device = session->device();
    REQUIRE(device.validationEnabled());
    CHECK(device.validationErrorCount() == 0);
    // usage = 0 breaks VUID-VkBufferCreateInfo-usage-requiredbitmask.
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = 256;
    info.usage = 0;
    VkBuffer buffer = VK_NULL_HANDLE;
    if (vkCreateBuffer(device.handle(), &info, nullptr, &buffer) == VK_SUCCESS && buffer) {
        vkDestroyBuffer(device.handle(), buffer, nullptr);
    }
    CHECK(device.validationErrorCount() >= 1);
    bool named = false;
    for (const auto& m : device.validationMessages()) {
        named |= m.find("VUID-VkBufferCreateInfo-usage-requiredbitmask") != std::string::npos;
    }
    CHECK_MESSAGE(named, "the layer reported something else than the provoked VUID");
    device.resetValidationCounters();
}

TEST_CASE("N views in one frame equal N single-view renders, and the views differ") {
    const uint32_t w = 160, h = 96, n = 3;
    auto session = makeSession(test::sessionDesc(test::samplePath("DamagedHelmet"), n, w, h));
    const auto& scene = session->scene();
    const auto cameras = render::orbitCameras(scene.bounds_min, scene.bounds_max, n);
    const auto together = test::renderFrames(session->renderer(), test::requestsFor(cameras, w, h));
    REQUIRE(together.size() == n);
    for (uint32_t i = 0; i < n; ++i) {
        const auto alone =
            test::renderFrames(session->renderer(), test::requestsFor({cameras[i]}, w, h));
        REQUIRE(alone.size() == 1);
        const CompareResult diff = compareImages(alone[0], together[i], 0);
        CHECK_MESSAGE(diff.max_diff == 0, "view " << i << " differs from its single-view render");
    }
    for (uint32_t i = 0; i < n; ++i) {
        for (uint32_t j = i + 1; j < n; ++j) {
            const CompareResult diff = compareImages(together[i], together[j], 8);
            CHECK_MESSAGE(diff.share_over > 0.05, "views " << i << " and " << j << " look alike");
        }
    }
    CHECK(session->device().validationMessageCount() == 0);
}

TEST_CASE("compute and full-screen-triangle lighting and tonemap draw the same image") {
    // GPUs run the per-view lighting and tonemap passes as compute, CPU devices as
    // full-screen triangles (render::PassKind): both, forced here on lavapipe, must agree,
    // blended surfaces and a smaller second view included.
    const uint32_t w = 160, h = 96;
    std::vector<Image8> images[2];
    for (int k = 0; k < 2; ++k) {
        auto desc = test::sessionDesc(test::samplePath("AlphaBlendModeTest"), 2, w, h);
        desc.renderer.passes = k == 0 ? render::PassKind::Fragment : render::PassKind::Compute;
        auto session = makeSession(desc);
        CHECK(session->renderer().computePasses() == (k == 1));
        const auto& scene = session->scene();
        const auto cameras = render::orbitCameras(scene.bounds_min, scene.bounds_max, 2);
        std::vector<render::ViewRequest> requests = {{cameras[0], w, h, true},
                                                     {cameras[1], w / 2, h / 2, true}};
        images[k] = test::renderFrames(session->renderer(), requests, 2);
        REQUIRE(images[k].size() == 2);
        CHECK(session->device().validationMessageCount() == 0);
    }
    for (size_t v = 0; v < 2; ++v) {
        const CompareResult diff = compareImages(images[0][v], images[1][v], 1);
        MESSAGE("view " << v << ": rmse " << diff.rmse << ", max " << diff.max_diff
                        << ", share over 1: " << diff.share_over);
        CHECK(diff.max_diff <= 2);  // the same shaders; only the blend unit's rounding differs
        CHECK(diff.share_over < 0.01);
    }
    // And the images are a scene, not two equally blank pictures.
    size_t lit = 0;
    const auto& rgba = images[1][0].rgba;
    for (size_t i = 0; i + 3 < rgba.size(); i += 4) lit += rgba[i] + rgba[i + 1] + rgba[i + 2] > 60;
    CHECK(lit > size_t{w} * h / 5);
}

TEST_CASE("a smaller view renders into a sub-rectangle of the largest target") {
    auto session = makeSession(test::sessionDesc(test::samplePath("BoxTextured"), 2, 128, 96));
    const auto& scene = session->scene();
    auto cameras = render::orbitCameras(scene.bounds_min, scene.bounds_max, 1);
    std::vector<render::ViewRequest> requests = {{cameras[0], 128, 96, true},
                                                 {cameras[0], 64, 48, true}};
    const auto images = test::renderFrames(session->renderer(), requests, 2);
    REQUIRE(images.size() == 2);
    CHECK(images[0].width == 128);
    CHECK(images[1].width == 64);
    CHECK(images[1].height == 48);
    CHECK(images[1].rgba.size() == 64u * 48u * 4u);
    CHECK(session->device().validationMessageCount() == 0);
}

TEST_CASE("every shared glTF sample loads and renders with zero validation messages") {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(LANTERN_SAMPLES_DIR)) {
        if (entry.is_directory()) names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    REQUIRE(names.size() >= 5);
    for (const auto& name : names) {
        CAPTURE(name);
        auto session = makeSession(test::sessionDesc(test::samplePath(name), 2, 96, 64));
        const auto& scene = session->scene();
        const auto images = test::renderFrames(
            session->renderer(),
            test::requestsFor(render::orbitCameras(scene.bounds_min, scene.bounds_max, 2), 96, 64));
        REQUIRE(images.size() == 2);
        // Something was drawn: the image is not the bare sky everywhere.
        std::set<uint32_t> colours;
        for (size_t p = 0; p < images[0].rgba.size(); p += 4) {
            colours.insert(uint32_t(images[0].rgba[p]) << 16 |
                           uint32_t(images[0].rgba[p + 1]) << 8 | images[0].rgba[p + 2]);
        }
        CHECK(colours.size() > 50);
        CHECK(session->device().validationMessageCount() == 0);
    }
}

TEST_CASE("the program does not link libvulkan and says so clearly without a loader") {
    const auto elf = test::runProgram("readelf -d " + test::lanternProgram());
    REQUIRE(elf.exit_code == 0);
    CHECK(elf.output.find("NEEDED") != std::string::npos);
    CHECK(elf.output.find("libvulkan") == std::string::npos);
    const auto help = test::runProgram("LANTERN_VULKAN_LOADER=/nonexistent/libvulkan.so.1 " +
                                       test::lanternProgram() + " --help");
    CHECK(help.exit_code == 0);
    const auto caps = test::runProgram("LANTERN_VULKAN_LOADER=/nonexistent/libvulkan.so.1 " +
                                       test::lanternProgram() + " caps");
    CHECK(caps.exit_code == 1);
    CHECK(caps.output.find("no Vulkan loader") != std::string::npos);
    CHECK(caps.output.find("/nonexistent/libvulkan.so.1") != std::string::npos);
    CHECK(caps.output.find("host score 0") != std::string::npos);  // never elected
}

TEST_CASE("lantern caps --json has the tier-deciding fields") {
    const auto caps = test::runProgram(test::lanternProgram() + " caps --json --no-calibration");
    REQUIRE(caps.exit_code == 0);
    const auto json = nlohmann::json::parse(caps.output.substr(caps.output.find('{')));
    CHECK(json["schema"] == "lantern.caps/2");
    CHECK(json["chosen_tier"] == "raster");
    REQUIRE(json["devices"].size() >= 1);
    const auto& d = json["devices"][0];
    for (const char* key :
         {"name", "type", "vendor_id", "driver_name", "driver_version", "api_version",
          "memory_heaps", "max_image_dimension_2d", "features", "tiers"}) {
        CHECK_MESSAGE(d.contains(key), key);
    }
    for (const char* key : {"dynamic_rendering", "synchronization2", "buffer_device_address",
                            "descriptor_indexing", "timestamps", "acceleration_structure",
                            "ray_query", "ray_tracing_pipeline", "invocation_reorder"}) {
        CHECK_MESSAGE(d["features"].contains(key), key);
    }
    CHECK(d["tiers"].size() == 4);
    // The election's score (issue 9): measured on lavapipe or read from the cache, never 0
    // on a machine that renders, with the workload it stands for.
    const auto& score = json["host_score"];
    CHECK(score["score"].get<uint32_t>() > 0);
    // From the tier calibration where one is cached (--no-calibration measures none), else
    // the fixed workload's, and it says which.
    const std::string source = score["source"];
    CHECK((source == "measured" || source == "cache" || source == "calibration-cache"));
    CHECK(score["from"] == (source == "calibration-cache" ? "tier calibration" : "fixed workload"));
    CHECK(score["workload"].get<std::string>().find("640x360") != std::string::npos);
    CHECK(!score["key"].get<std::string>().empty());
}

TEST_CASE("lantern render: bad input ends with a clear message and a non-zero exit") {
    const std::string exe = test::lanternProgram();
    auto missing = test::runProgram(exe + " render --scene /nonexistent/scene.gltf --out /tmp");
    CHECK(missing.exit_code != 0);
    CHECK(missing.output.find("/nonexistent/scene.gltf") != std::string::npos);
    auto size = test::runProgram(exe + " render --size 12xfoo");
    CHECK(size.exit_code == 2);
    CHECK(size.output.find("--size '12xfoo'") != std::string::npos);
    auto camera = test::runProgram(exe + " render --camera 1,2,3");
    CHECK(camera.exit_code == 2);
    CHECK(camera.output.find("--camera '1,2,3'") != std::string::npos);
    auto unknown = test::runProgram(exe + " render --bogus");
    CHECK(unknown.exit_code == 2);
    CHECK(unknown.output.find("unknown argument '--bogus'") != std::string::npos);
}

TEST_CASE("a retired buffer lives until the frame that may use it has completed") {
    // Two frames in flight, as on a GPU (a CPU device picks one by default).
    auto desc = test::sessionDesc(test::samplePath("Box"), 1, 64, 64);
    desc.renderer.frames_in_flight = 2;
    auto session = makeSession(desc);
    auto& renderer = session->renderer();
    REQUIRE(renderer.framesInFlight() == 2);
    const auto& scene = session->scene();
    const auto requests =
        test::requestsFor(render::orbitCameras(scene.bounds_min, scene.bounds_max, 1), 64, 64);
    renderer.render(requests, nullptr);
    renderer.retire(vk::Buffer(session->device(), {1024, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT}));
    CHECK(renderer.retiredPending() == 1);
    renderer.render(requests, nullptr);  // frame 0 may still run: the buffer stays
    CHECK(renderer.retiredPending() == 1);
    renderer.render(requests, nullptr);  // reuses frame 0's slot: frame 0 completed first
    CHECK(renderer.retiredPending() == 0);
    renderer.flush(nullptr);
    renderer.retire(vk::Buffer(session->device(), {1024, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT}));
    CHECK(renderer.retiredPending() == 0);  // nothing in flight: destroyed at once
    CHECK(session->device().validationMessageCount() == 0);
}

TEST_CASE("one frame in flight: the next render completes the previous frame first") {
    auto desc = test::sessionDesc(test::samplePath("Box"), 1, 64, 64);
    desc.renderer.frames_in_flight = 1;
    auto session = makeSession(desc);
    auto& renderer = session->renderer();
    REQUIRE(renderer.framesInFlight() == 1);
    const auto& scene = session->scene();
    const auto requests =
        test::requestsFor(render::orbitCameras(scene.bounds_min, scene.bounds_max, 1), 64, 64);
    std::vector<uint64_t> completed;
    const auto done = [&](const render::CompletedFrame& f) { completed.push_back(f.frame); };
    renderer.render(requests, done);
    renderer.retire(vk::Buffer(session->device(), {1024, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT}));
    CHECK(renderer.retiredPending() == 1);
    CHECK(completed.empty());
    renderer.render(requests, done);  // frame 0's slot again: it completes first
    CHECK(completed == std::vector<uint64_t>{0});
    CHECK(renderer.retiredPending() == 0);
    renderer.flush(done);
    CHECK(completed == std::vector<uint64_t>{0, 1});
    CHECK(session->device().validationMessageCount() == 0);
}

TEST_CASE("dynamic instances: drawn where placed, hidden per view") {
    const uint32_t w = 96, h = 64;
    auto session = makeSession(test::sessionDesc(test::samplePath("Box"), 2, w, h));
    const auto& scene = session->scene();
    auto cameras = render::orbitCameras(scene.bounds_min, scene.bounds_max, 1);
    const auto requests = test::requestsFor({cameras[0], cameras[0]}, w, h);
    auto& renderer = session->renderer();
    const auto plain = test::renderFrames(renderer, requests);
    // A second box between the camera and the scene, hidden in view 1 only.
    const glm::vec3 toward = glm::normalize(cameras[0].eye - cameras[0].target);
    render::DynamicInstance box;
    box.mesh = 0;
    box.world = glm::translate(glm::mat4(1.0f), cameras[0].target + toward * 0.8f) *
                glm::scale(glm::mat4(1.0f), glm::vec3(0.3f));
    box.tint = glm::vec4(1.0f, 0.2f, 0.2f, 1.0f);
    box.hidden_in_views = 1u << 1;
    box.cast_shadow = false;  // a shadow would (rightly) show in view 1 too
    render::FrameContent content;
    content.instances = std::span<const render::DynamicInstance>(&box, 1);
    std::vector<Image8> placed(2);
    auto keep = [&](const render::CompletedFrame& f) {
        for (const auto& v : f.images) {
            placed[v.view].width = v.width;
            placed[v.view].height = v.height;
            placed[v.view].rgba.assign(v.rgba, v.rgba + size_t(v.width) * v.height * 4);
        }
    };
    renderer.render(requests, keep, content);
    renderer.flush(keep);
    CHECK(compareImages(placed[0], plain[0], 8).share_over > 0.01);  // the box shows
    CHECK(compareImages(placed[1], plain[1], 0).max_diff <= 1);      // hidden there
    CHECK(session->device().validationMessageCount() == 0);
}
