// Ray-traced primary visibility (issue 11: "primary visibility by ray tracing as an option of
// the ReSTIR tiers ... a non-linear camera: --lens fisheye:DEG ... temporal reuse reprojecting
// through the lens model"). A pinhole's camera rays write the raster's G-buffer (the lit image
// agrees with the raster's to a stated rmse); a 180° fisheye sees what a 90° pinhole does not,
// where r = f theta puts it; restir-di's temporal reuse under an orbiting fisheye still beats
// RIS alone, and fails when the reprojection is made a pinhole's on purpose. lavapipe,
// validation on, ≤ 320x180.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "RestirScenes.h"

using namespace lantern;
using namespace lantern::test::restir;

namespace {

render::RenderToggles bruteForce(bool rt_primary) {
    render::RenderToggles t = restirToggles(false, 0, true);
    t.rt_primary = rt_primary;
    return t;
}

// RMSE over the colour channels (0..255) of two images, and the share of pixels that differ
// by more than 16 in some channel (edges, where one sample per pixel lands on another surface).
struct ImageDiff {
    double rmse = 0.0;
    double far_share = 0.0;
};
ImageDiff compare(const Image8& a, const Image8& b) {
    REQUIRE(a.rgba.size() == b.rgba.size());
    double sum = 0.0;
    size_t far = 0;
    const size_t pixels = a.rgba.size() / 4;
    for (size_t p = 0; p < pixels; ++p) {
        int worst = 0;
        for (int c = 0; c < 3; ++c) {
            const int d = int(a.rgba[p * 4 + c]) - int(b.rgba[p * 4 + c]);
            sum += double(d * d);
            worst = std::max(worst, std::abs(d));
        }
        far += worst > 16 ? 1 : 0;
    }
    return {std::sqrt(sum / double(pixels * 3)), double(far) / double(pixels)};
}

std::unique_ptr<session::RenderSession> rtSession(const std::filesystem::path& scene,
                                                  uint32_t width, uint32_t height) {
    auto desc = test::sessionDesc(scene, 1, width, height);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.renderer.debug_restir_readback = true;
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    REQUIRE(s.value()->renderer().rtPrimaryAvailable());
    return std::move(s.value());
}

}  // namespace

TEST_CASE("rt-primary: a pinhole's camera rays light the image as the raster G-buffer does") {
    struct Case {
        const char* name;
        std::filesystem::path scene;
        double max_rmse;
        double max_far_share;
    };
    test::TempDir dir;
    // Measured: floor 0 (not one 8-bit step), DamagedHelmet rmse 0.63 with 0.007 % of pixels
    // off by > 16 (before the ray differentials: 9.4 at 480x270, whole 2x2 quads on UV seams).
    const Case cases[] = {{"floor", writeFloorScene(dir), 1.0, 0.005},
                          // Textures (mip by the quad's UV derivatives), normal map, emission.
                          {"DamagedHelmet", test::samplePath("DamagedHelmet"), 2.0, 0.005}};
    for (const Case& c : cases) {
        // A session each, so both draw frame 0 (the brute force jitters the emissive
        // triangles' samples per frame: the helmet's emission is a light).
        auto s = rtSession(c.scene, kW, kH);
        auto s_rays = rtSession(c.scene, kW, kH);
        const SceneData& data = s->scene();
        render::Camera camera = c.name == std::string("floor")
                                    ? floorCamera()
                                    : render::orbitCameras(data.bounds_min, data.bounds_max, 1)[0];
        const auto views = test::requestsFor({camera}, kW, kH);
        s->renderer().setToggles(bruteForce(false));
        const Image8 raster = test::renderFrames(s->renderer(), views)[0];
        s_rays->renderer().setToggles(bruteForce(true));
        const Image8 rays = test::renderFrames(s_rays->renderer(), views)[0];
        const ImageDiff d = compare(raster, rays);
        MESSAGE(std::string(c.name)
                << ": RT primary vs raster G-buffer (restir-di brute force, 160x90): rmse "
                << d.rmse << " of 255, " << 100.0 * d.far_share << " % of pixels off by > 16");
        CHECK(d.rmse < c.max_rmse);
        CHECK(d.far_share < c.max_far_share);
        // Not trivially equal: a lit scene, drawn.
        CHECK(compare(raster, Image8::make(raster.width, raster.height)).rmse > 20.0);
        CHECK(s->device().validationMessageCount() == 0);
        CHECK(s_rays->device().validationMessageCount() == 0);
    }
}

TEST_CASE("rt-primary: restir-di on camera-ray G-buffers converges as on the raster's") {
    test::TempDir dir;
    const auto scene = writeFloorScene(dir);
    auto s = rtSession(scene, kW, kH);
    auto brute = rtSession(scene, kW, kH);
    const auto lights = manyLights();
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    brute->renderer().setToggles(bruteForce(true));
    const Texels ref_rt = renderRestir(brute->renderer(), views, lights)[0];
    brute->renderer().setToggles(bruteForce(false));
    const Texels ref_raster = renderRestir(brute->renderer(), views, lights)[0];
    const double ref_gap = relMse(ref_rt, ref_raster);
    render::RenderToggles t = restirToggles(true, 2, false);
    t.rt_primary = true;
    s->renderer().setToggles(t);
    Texels img;
    for (uint32_t f = 0; f < 12; ++f) img = renderRestir(s->renderer(), views, lights)[0];
    const double rel = relMse(img, ref_rt);
    MESSAGE("brute force RT vs raster primary relMSE " << ref_gap << "; restir-di on RT primary, "
                                                       << "frame 12 relMSE " << rel);
    CHECK(ref_gap < 0.01);
    CHECK(rel < 0.05);
    CHECK(s->device().validationMessageCount() == 0);
}

namespace {

// An emissive red cube (black base colour: it reflects nothing) 6 m from an eye at 1.5 m
// height, 85° to the right of the view axis (-z), over a grey ground.
constexpr float kOffAxisDegrees = 85.0f;
std::filesystem::path writeSideCubeScene(const test::TempDir& dir) {
    test::AssetBuilder a;
    test::addGround(a);
    const float t = glm::radians(kOffAxisDegrees);
    test::addCube(a, {6.0f * std::sin(t), 1.5f, -6.0f * std::cos(t)}, 0.3f);
    a.gltf["materials"] = nlohmann::json::array(
        {{{"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.9}}}},
         {{"emissiveFactor", {1.0, 0.0, 0.0}},
          {"pbrMetallicRoughness",
           {{"baseColorFactor", {0.0, 0.0, 0.0, 1.0}}, {"metallicFactor", 0.0}}}}});
    a.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    a.gltf["meshes"][1]["primitives"][0]["material"] = 1;
    return a.writeGltf(dir.path(), "side");
}

// The centroid (pixel centres) of the pixels that show the red cube, and how many.
struct Blob {
    double x = 0.0, y = 0.0;
    size_t count = 0;
};
Blob redBlob(const Image8& img) {
    Blob b;
    for (uint32_t y = 0; y < img.height; ++y)
        for (uint32_t x = 0; x < img.width; ++x) {
            const uint8_t* p = &img.rgba[(size_t(y) * img.width + x) * 4];
            if (p[0] < 120 || p[1] > 60 || p[2] > 60) continue;
            b.x += x + 0.5;
            b.y += y + 0.5;
            ++b.count;
        }
    if (b.count > 0) {
        b.x /= double(b.count);
        b.y /= double(b.count);
    }
    return b;
}

}  // namespace

TEST_CASE("rt-primary: a 180 degree fisheye sees 85 degrees off-axis, where r = f theta says") {
    constexpr uint32_t kFw = 320, kFh = 180;
    test::TempDir dir;
    auto s = rtSession(writeSideCubeScene(dir), kFw, kFh);
    auto& r = s->renderer();
    render::Camera camera;
    camera.eye = {0.0f, 1.5f, 0.0f};
    camera.target = {0.0f, 1.5f, -1.0f};
    camera.yfov_degrees = 90.0f;  // a pinhole's width spans 2 atan(16/9) = 121 degrees
    render::RenderToggles t = bruteForce(true);
    r.setToggles(t);
    const Blob pinhole = redBlob(test::renderFrames(r, test::requestsFor({camera}, kFw, kFh))[0]);
    camera.lens = {render::LensKind::Fisheye, 180.0f};
    const Blob fisheye = redBlob(test::renderFrames(r, test::requestsFor({camera}, kFw, kFh))[0]);
    // r = f theta with the width spanning 180 degrees: f = (W / 2) / 90 degrees.
    const double expect_x = kFw / 2.0 + (kFw / 2.0) * (kOffAxisDegrees / 90.0);
    MESSAGE("90 degree pinhole: " << pinhole.count
                                  << " red pixels; 180 degree fisheye: " << fisheye.count << " at ("
                                  << fisheye.x << ", " << fisheye.y << "), r = f theta expects ("
                                  << expect_x << ", " << kFh / 2.0 << ")");
    CHECK(pinhole.count == 0);
    REQUIRE(fisheye.count >= 4);
    CHECK(std::abs(fisheye.x - expect_x) < 1.5);
    CHECK(std::abs(fisheye.y - kFh / 2.0) < 1.5);
    // The raster tiers have no fisheye: without rt_primary the lens is a pinhole's.
    t.rt_primary = false;
    r.setToggles(t);
    CHECK(redBlob(test::renderFrames(r, test::requestsFor({camera}, kFw, kFh))[0]).count == 0);
    CHECK(s->device().validationMessageCount() == 0);
}

namespace {

render::Camera orbitFisheye(float degrees) {
    // Closer than the pinhole orbit (5.4 m from the cube, not 13.6): the floor fills most of
    // the 120 degree view.
    render::Camera c = floorCamera();
    const float a = glm::radians(degrees);
    const glm::vec3 e = (c.eye - c.target) * 0.4f;
    c.eye = c.target + glm::vec3(e.x * std::cos(a) - e.z * std::sin(a), e.y,
                                 e.x * std::sin(a) + e.z * std::cos(a));
    c.lens = {render::LensKind::Fisheye, 120.0f};
    return c;
}

struct OrbitResult {
    double median_ratio = 0.0;  // RIS alone's median relMSE / reuse's, frames 9-24
    double worst = 0.0;         // the worst frame's reuse / RIS
};

OrbitResult fisheyeOrbit(bool pinhole_motion) {
    test::TempDir dir;
    const auto scene = writeFloorScene(dir);
    auto s = rtSession(scene, kW, kH);
    auto other = rtSession(scene, kW, kH);
    const auto lights = manyLights();
    constexpr uint32_t kFrames = 24;
    render::RenderToggles reuse_toggles = restirToggles(true, 2, false);
    reuse_toggles.rt_primary = true;
    reuse_toggles.rt_primary_pinhole_motion = pinhole_motion;
    s->renderer().setToggles(reuse_toggles);
    std::vector<double> reuse, ris;
    for (uint32_t f = 0; f < kFrames; ++f) {
        const auto views = test::requestsFor({orbitFisheye(4.0f * float(f))}, kW, kH);
        const Texels img = renderRestir(s->renderer(), views, lights)[0];
        other->renderer().setToggles(bruteForce(true));
        const Texels ref = renderRestir(other->renderer(), views, lights)[0];
        render::RenderToggles ris_toggles = restirToggles(false, 0, false);
        ris_toggles.rt_primary = true;
        other->renderer().setToggles(ris_toggles);
        ris.push_back(relMse(renderRestir(other->renderer(), views, lights)[0], ref));
        reuse.push_back(relMse(img, ref));
    }
    OrbitResult out;
    for (uint32_t f = 0; f < kFrames; ++f) out.worst = std::max(out.worst, reuse[f] / ris[f]);
    std::vector<double> a(reuse.begin() + 8, reuse.end()), b(ris.begin() + 8, ris.end());
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    out.median_ratio = b[b.size() / 2] / a[a.size() / 2];
    CHECK(s->device().validationMessageCount() == 0);
    return out;
}

}  // namespace

TEST_CASE("rt-primary: an orbiting fisheye's temporal reuse reprojects through the lens") {
    const OrbitResult lens = fisheyeOrbit(false);
    const OrbitResult broken = fisheyeOrbit(true);
    MESSAGE("120 degree fisheye orbiting 4 deg a frame: RIS alone / reuse median relMSE "
            << lens.median_ratio << " (worst frame reuse/RIS " << lens.worst
            << "); reprojected through a pinhole instead: " << broken.median_ratio << " (worst "
            << broken.worst << ")");
    // Measured: 26.4x lower (worst frame 0.09x RIS); through a pinhole 10.5x (spatial reuse
    // still works, temporal merges mostly land on other surfaces or are rejected). The bound
    // sits between, so the broken reprojection fails it.
    CHECK(lens.median_ratio > 16.0);
    CHECK(lens.worst < 0.5);
    CHECK_FALSE(broken.median_ratio > 16.0);
    CHECK(broken.median_ratio < lens.median_ratio / 2.0);
}

TEST_CASE("rt-primary: --primary and --lens refuse what they cannot draw, naming the flag") {
    const std::string exe = test::lanternProgram();
    const auto expect = [&](const std::string& args, const std::string& message) {
        const auto r = test::runProgram(exe + " " + args);
        INFO("lantern " << args << ":\n" << r.output);
        CHECK(r.exit_code == 2);
        CHECK(r.output.find(message) != std::string::npos);
    };
    expect("render --primary rt", "--primary rt: only with --tier restir-di or restir-gi");
    expect("render --tier rt-shadows --primary rt", "--primary rt: only with --tier restir-di");
    expect("render --tier restir-di --primary gpu", "--primary 'gpu': expected raster or rt");
    expect("render --tier restir-di --lens fisheye:180", "--lens fisheye: needs --primary rt");
    expect("render --tier restir-di --primary rt --lens fisheye:190",
           "--lens 'fisheye:190': a fisheye spans more than 0 and at most 180 degrees");
    expect("render --tier restir-di --primary rt --lens fisheye:wide",
           "--lens 'fisheye:wide': 'wide' is not a number of degrees");
    expect("render --tier restir-di --primary rt --lens 3:fisheye:120 --views 2",
           "--lens 3:...: there are 2 views");
    expect("render --tier restir-di --primary rt --lens barrel", "--lens 'barrel': expected");
    expect("play --frames 1 --primary rt", "--primary rt: only with --tier restir-di");
}

// The H100's driver has RT pipelines and no ray query: the RT-only variant with its fisheye
// and the GI tier run there (--rt-path pipeline forces that path on lavapipe), validation clean.
TEST_CASE("rt-primary: render draws --primary rt with a fisheye and restir-gi by RT pipeline") {
    const std::string exe = test::lanternProgram();
    test::TempDir dir;
    for (const char* args : {"--tier restir-gi", "--tier restir-di --primary rt --lens fisheye:180",
                             "--tier restir-gi --primary rt --lens fisheye:180"}) {
        const auto r = test::runProgram(exe + " render " + std::string(args) +
                                        " --rt-path pipeline --validation --size 64x36 --frames 2 "
                                        "--out " +
                                        dir.path().string());
        INFO("lantern render " << args << ":\n" << r.output);
        CHECK(r.exit_code == 0);
        CHECK(r.output.find("rays by rt-pipeline") != std::string::npos);
        CHECK(r.output.find("validation") == r.output.find("validation on"));  // no messages
        CHECK(std::filesystem::exists(dir.path() / "view0.png"));
    }
}
