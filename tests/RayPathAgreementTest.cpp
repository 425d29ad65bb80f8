// The two ray paths of restir-di and of the reference agree (lavapipe 25 has both: a
// session per path, DeviceDesc::rt_path Query or Pipeline). restir-di: with the same seeds
// (frame numbers, pixels) every frame of both paths, reuse off and on, on a floor with an
// occluder and 64 point lights and on the arena (alpha-masked leaves: the any-hit shader's
// alpha test against the ray query's candidate loop), compared per frame as the ReSTIR image
// itself (linear RGBA16F) and as the tonemapped frame. The reference: its HDR image of both
// paths by relMSE. restir-gi likewise, its GI image and the frame (the bounce's closest hit:
// the ray query's candidate loop against the closest-hit + any-hit shaders). Measured
// identical on lavapipe 25 (0 difference everywhere); the bounds leave room for another
// driver's rounding. 160x90, at most 8 frames per run; validation on.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "GltfTestAssets.h"
#include "GpuTestUtil.h"
#include "OccluderScene.h"
#include "image/HdrImage.h"
#include "image/ImageCompare.h"
#include "render/Camera.h"
#include "session/ReferenceRender.h"

using namespace lantern;

namespace {

constexpr uint32_t kW = 160, kH = 90;

// A 12 m floor and a 2 m cube 1 m over it (RestirTest's floor scene), dielectric.
std::filesystem::path writeFloorScene(const test::TempDir& dir) {
    test::AssetBuilder a;
    test::addGround(a);
    test::addCube(a, {0.0f, 2.0f, 0.0f}, 1.0f);
    a.gltf["materials"] = nlohmann::json::array(
        {{{"doubleSided", true},
          {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}}});
    a.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    a.gltf["meshes"][1]["primitives"][0]["material"] = 0;
    return a.writeGltf(dir.path(), "floor");
}

// 64 point lights on an 8x8 grid over the floor, colours and powers from a fixed seed.
std::vector<gpu::LightGpu> gridLights() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<gpu::LightGpu> out;
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            gpu::LightGpu l{};
            l.position_range = {-5.25f + 1.5f * float(i), 0.5f + u(rng), -5.25f + 1.5f * float(j),
                                4.0f};
            l.color_intensity = {0.3f + 0.7f * u(rng), 0.3f + 0.7f * u(rng), 0.3f + 0.7f * u(rng),
                                 0.2f + 2.0f * u(rng)};
            l.direction_type = {0, -1, 0, float(LANTERN_LIGHT_POINT)};
            l.cone = {-1, 1, 0, 0};
            out.push_back(l);
        }
    return out;
}

render::Camera floorCamera() {
    render::Camera c;
    c.eye = {-7.0f, 9.0f, -8.0f};
    c.target = {0.0f, 0.5f, 0.0f};
    return c;
}

std::unique_ptr<session::RenderSession> pathSession(const std::filesystem::path& scene,
                                                    vk::RayPathRequest path, bool reference) {
    auto desc = test::sessionDesc(scene, 1, kW, kH);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.device.rt_path = path;
    desc.renderer.debug_restir_readback = !reference;
    if (reference) {  // the reference writes hdr as a storage image: compute lighting passes
        desc.renderer.passes = render::PassKind::Compute;
        desc.renderer.debug_hdr_readback = true;
    }
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    const vk::RayPath want =
        path == vk::RayPathRequest::Query ? vk::RayPath::Query : vk::RayPath::Pipeline;
    REQUIRE(s.value()->renderer().rtPath() == want);
    if (reference)
        REQUIRE(s.value()->renderer().referenceAvailable());
    else
        REQUIRE(s.value()->renderer().restirAvailable());
    return std::move(s.value());
}

struct Frame {
    Image8 ldr;
    std::vector<glm::vec4> restir;  // restir-di's image, or restir-gi's with `gi`
};

// One frame of one view, completed at once: the tonemapped image and the ReSTIR (or GI) image.
Frame renderFrame(render::Renderer& renderer, const render::Camera& camera,
                  std::span<const gpu::LightGpu> lights, bool gi = false) {
    auto views = test::requestsFor({camera}, kW, kH);
    views[0].read_restir = !gi;
    views[0].read_restir_gi = gi;
    Frame out;
    const auto keep = [&](const render::CompletedFrame& f) {
        for (const auto& v : f.images) {
            out.ldr.width = v.width;
            out.ldr.height = v.height;
            out.ldr.rgba.assign(v.rgba, v.rgba + size_t(v.width) * v.height * 4);
        }
        for (const auto& img : gi ? f.restir_gi : f.restir) out.restir = img.texels;
    };
    render::FrameContent content;
    content.lights = lights;
    renderer.render(views, keep, content);
    renderer.flush(keep);
    REQUIRE(out.restir.size() == size_t(kW) * kH);
    REQUIRE(out.ldr.rgba.size() == size_t(kW) * kH * 4);
    return out;
}

render::RenderToggles restirToggles(bool temporal, uint32_t spatial, bool brute_force) {
    render::RenderToggles t;
    t.restir_di = true;
    t.restir_temporal = temporal;
    t.restir_spatial_passes = spatial;
    t.restir_brute_force = brute_force;
    return t;
}

struct Agreement {
    double worst_ldr_rmse = 0.0;  // of 255, over frames
    int worst_ldr_max = 0;
    double worst_restir_rel = 0.0;  // max |a - b| / (|b| + 1e-3) over pixels and channels
    double lit_share = 0.0;         // ReSTIR image pixels with light, the last frame
};

// Both paths `frames` frames of the same toggles from a fresh history (a frame without
// restir-di first), compared frame by frame.
Agreement compareRuns(session::RenderSession& query, session::RenderSession& pipeline,
                      const render::RenderToggles& toggles, uint32_t frames,
                      const render::Camera& camera, std::span<const gpu::LightGpu> lights) {
    const bool gi = toggles.restir_gi;
    Agreement a;
    for (session::RenderSession* s : {&query, &pipeline}) {
        s->renderer().setToggles(render::RenderToggles{});
        test::renderFrames(s->renderer(), test::requestsFor({camera}, kW, kH), 1);
        s->renderer().setToggles(toggles);
    }
    for (uint32_t f = 0; f < frames; ++f) {
        const Frame q = renderFrame(query.renderer(), camera, lights, gi);
        const Frame p = renderFrame(pipeline.renderer(), camera, lights, gi);
        const CompareResult c = compareImages(q.ldr, p.ldr, 2);
        a.worst_ldr_rmse = std::max(a.worst_ldr_rmse, c.rmse);
        a.worst_ldr_max = std::max(a.worst_ldr_max, c.max_diff);
        size_t lit = 0;
        for (size_t i = 0; i < q.restir.size(); ++i) {
            for (int ch = 0; ch < 3; ++ch) {
                const double d = std::abs(double(q.restir[i][ch]) - double(p.restir[i][ch]));
                a.worst_restir_rel =
                    std::max(a.worst_restir_rel, d / (std::abs(double(q.restir[i][ch])) + 1e-3));
            }
            lit += q.restir[i].r + q.restir[i].g + q.restir[i].b > 0.0f ? 1 : 0;
        }
        a.lit_share = double(lit) / double(q.restir.size());
    }
    return a;
}

void checkAgreement(const char* what, const Agreement& a, double min_lit_share = 0.2) {
    MESSAGE(std::string(what) << ": per-frame worst tonemapped rmse " << a.worst_ldr_rmse
                              << "/255, max " << a.worst_ldr_max
                              << "/255; ReSTIR image worst relative difference "
                              << a.worst_restir_rel << "; lit share " << a.lit_share);
    CHECK(a.lit_share > min_lit_share);  // there is light to compare
    CHECK(a.worst_ldr_rmse < 0.5);
    CHECK(a.worst_ldr_max <= 2);
    CHECK(a.worst_restir_rel < 0.01);
}

}  // namespace

TEST_CASE("restir-di: ray-query and RT-pipeline paths agree frame by frame, reuse off and on") {
    test::TempDir dir;
    const auto scene = writeFloorScene(dir);
    auto query = pathSession(scene, vk::RayPathRequest::Query, false);
    auto pipeline = pathSession(scene, vk::RayPathRequest::Pipeline, false);
    CHECK_FALSE(pipeline->device().info().ray_query);
    const auto lights = gridLights();
    const render::Camera camera = floorCamera();
    checkAgreement("brute force", compareRuns(*query, *pipeline, restirToggles(false, 0, true), 1,
                                              camera, lights));
    checkAgreement("RIS only", compareRuns(*query, *pipeline, restirToggles(false, 0, false), 4,
                                           camera, lights));
    checkAgreement(
        "temporal + spatial x2",
        compareRuns(*query, *pipeline, restirToggles(true, 2, false), 8, camera, lights));
    CHECK(query->device().validationMessageCount() == 0);
    CHECK(pipeline->device().validationMessageCount() == 0);
}

TEST_CASE("restir-di: ray-query and RT-pipeline paths agree on the arena (alpha-tested leaves)") {
    const auto scene = test::defaultScene();
    auto query = pathSession(scene, vk::RayPathRequest::Query, false);
    auto pipeline = pathSession(scene, vk::RayPathRequest::Pipeline, false);
    const auto& sd = query->scene();
    const render::Camera camera = render::orbitCameras(sd.bounds_min, sd.bounds_max, 1).front();
    const Agreement a =
        compareRuns(*query, *pipeline, restirToggles(true, 2, false), 6, camera, {});
    MESSAGE("arena, temporal + spatial x2: per-frame worst tonemapped rmse "
            << a.worst_ldr_rmse << "/255, max " << a.worst_ldr_max
            << "/255; ReSTIR image worst relative difference " << a.worst_restir_rel
            << "; lit share " << a.lit_share);
    CHECK(a.lit_share > 0.05);
    CHECK(a.worst_ldr_rmse < 0.5);
    CHECK(a.worst_ldr_max <= 2);
    CHECK(a.worst_restir_rel < 0.01);
    CHECK(query->device().validationMessageCount() == 0);
    CHECK(pipeline->device().validationMessageCount() == 0);
}

render::RenderToggles giToggles(bool temporal, uint32_t spatial, bool brute_force) {
    render::RenderToggles t = restirToggles(true, 2, false);
    t.restir_gi = true;
    t.restir_gi_temporal = temporal;
    t.restir_gi_spatial_passes = spatial;
    t.restir_gi_brute_force = brute_force;
    return t;
}

// restir-gi's bounce: a closest-hit ray by ray query's candidate loop, or by traceRayEXT with
// RtClosest.rchit and the alpha-testing any-hit shader (ShadowRayPipeline's hit group 1).
TEST_CASE("restir-gi: ray-query and RT-pipeline paths agree frame by frame, reuse off and on") {
    test::TempDir dir;
    struct Case {
        const char* name;
        std::filesystem::path scene;
        bool floor;
    };
    for (const Case& c : {Case{"floor, 64 lights", writeFloorScene(dir), true},
                          Case{"arena", test::defaultScene(), false}}) {
        auto query = pathSession(c.scene, vk::RayPathRequest::Query, false);
        auto pipeline = pathSession(c.scene, vk::RayPathRequest::Pipeline, false);
        REQUIRE(query->renderer().restirGiAvailable());
        REQUIRE(pipeline->renderer().restirGiAvailable());
        const auto& sd = query->scene();
        const render::Camera camera =
            c.floor ? floorCamera() : render::orbitCameras(sd.bounds_min, sd.bounds_max, 1).front();
        const std::vector<gpu::LightGpu> lights =
            c.floor ? gridLights() : std::vector<gpu::LightGpu>{};
        const std::string name = std::string("restir-gi, ") + c.name;
        if (c.floor)
            checkAgreement(
                (name + ", brute force").c_str(),
                compareRuns(*query, *pipeline, giToggles(false, 0, true), 1, camera, lights));
        checkAgreement((name + ", temporal + spatial").c_str(),
                       compareRuns(*query, *pipeline, giToggles(true, 1, false), c.floor ? 6 : 4,
                                   camera, lights),
                       c.floor ? 0.2 : 0.05);
        CHECK(query->device().validationMessageCount() == 0);
        CHECK(pipeline->device().validationMessageCount() == 0);
    }
}

// Camera rays: RtGbuffer.frag's ray query against RtGbuffer.rgen (closest-hit + the raster's
// face and alpha rules in RtPrimary.rahit) and the copy into the attachments. The lit frame and
// the ReSTIR / GI image read every G-buffer target (depth, normals, albedo, material, motion).
TEST_CASE("rt-primary: ray-query and RT-pipeline paths agree, pinhole and 180 degree fisheye") {
    const auto scene = test::defaultScene();
    auto query = pathSession(scene, vk::RayPathRequest::Query, false);
    auto pipeline = pathSession(scene, vk::RayPathRequest::Pipeline, false);
    REQUIRE(query->renderer().rtPrimaryAvailable());
    REQUIRE(pipeline->renderer().rtPrimaryAvailable());
    const auto& sd = query->scene();
    render::Camera camera = render::orbitCameras(sd.bounds_min, sd.bounds_max, 1).front();
    render::RenderToggles di = restirToggles(true, 2, false);
    di.rt_primary = true;
    const Agreement pinhole = compareRuns(*query, *pipeline, di, 4, camera, {});
    checkAgreement("rt-primary, arena, pinhole, restir-di", pinhole, 0.05);
    camera.lens = {render::LensKind::Fisheye, 180.0f};
    render::RenderToggles gi = giToggles(true, 1, false);
    gi.rt_primary = true;
    checkAgreement("rt-primary, arena, fisheye 180, restir-gi",
                   compareRuns(*query, *pipeline, gi, 3, camera, {}), 0.02);  // mostly sky
    CHECK(query->device().validationMessageCount() == 0);
    CHECK(pipeline->device().validationMessageCount() == 0);
}

TEST_CASE("reference: ray-query and RT-pipeline paths draw the same image") {
    test::TempDir dir;
    const auto floor = writeFloorScene(dir);
    const auto lights = gridLights();
    render::FrameContent content;
    content.lights = lights;
    const auto arena = test::defaultScene();
    struct Case {
        const char* name;
        std::filesystem::path scene;
        const render::FrameContent* content;
    };
    const render::FrameContent none;
    for (const Case& c : {Case{"floor, 64 lights", floor, &content}, Case{"arena", arena, &none}}) {
        auto query = pathSession(c.scene, vk::RayPathRequest::Query, true);
        auto pipeline = pathSession(c.scene, vk::RayPathRequest::Pipeline, true);
        const auto& sd = query->scene();
        const render::Camera camera =
            c.content == &content ? floorCamera()
                                  : render::orbitCameras(sd.bounds_min, sd.bounds_max, 1).front();
        render::RenderToggles on;
        on.reference = true;
        ImageF images[2];
        session::RenderSession* sessions[2] = {query.get(), pipeline.get()};
        for (int i = 0; i < 2; ++i) {
            sessions[i]->renderer().setToggles(on);
            auto img = session::renderHdr(*sessions[i], camera, kW, kH, *c.content);
            REQUIRE_MESSAGE(img.ok(), (img.ok() ? "" : img.error()));
            images[i] = std::move(*img);
        }
        double sum = 0.0;
        for (float f : images[0].rgb) sum += f;
        auto rel = relMse(images[1], images[0]);
        REQUIRE(rel.ok());
        MESSAGE(std::string(c.name) << ": reference by RT pipeline vs ray query, relMSE " << *rel
                                    << ", mean radiance " << sum / double(images[0].rgb.size()));
        CHECK(sum > 0.0);
        // Measured 0 (the paths trace the same rays through the same BVH); rays of half the
        // length on the pipeline path made 5e-5 (floor) and 0.017 (arena).
        CHECK(*rel < 1e-6);
        CHECK(query->device().validationMessageCount() == 0);
        CHECK(pipeline->device().validationMessageCount() == 0);
    }
}
