// The rt-shadows tier on the real device (lavapipe 25 has ray queries and RT pipelines):
// a known occluder's sun shadow, rays against the shadow map away from its edges, the
// ray-query and RT-pipeline paths against each other on the arena, zero validation
// messages, and a device without the features falling back to raster with the reason.
// Sizes stay at or below 320x180 and a few frames (CI runs on two cores).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "GltfTestAssets.h"
#include "GpuTestUtil.h"
#include "OccluderScene.h"
#include "SessionTestUtil.h"
#include "image/Image.h"
#include "image/ImageCompare.h"
#include "render/Camera.h"
#include "render/SceneLighting.h"
#include "session/GameHost.h"
#include "session/TierCalibration.h"
#include "tier/TierPolicy.h"

using namespace lantern;

namespace {

constexpr uint32_t kW = 320, kH = 180;

// A 12 m ground plane and a 2 m cube floating 1 m above it, lit by the default sun
// (no punctual lights): the cube's shadow falls on the ground toward -x, -z.
std::filesystem::path writeOccluderScene(const test::TempDir& dir) {
    test::AssetBuilder a;
    test::addGround(a);
    test::addCube(a, {0.0f, 2.0f, 0.0f}, 1.0f);
    // Both sides of the cube's faces lit: whichever winding the generator produced.
    a.gltf["materials"] = nlohmann::json::array({{{"doubleSided", true}}});
    a.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    a.gltf["meshes"][1]["primitives"][0]["material"] = 0;
    return a.writeGltf(dir.path(), "occluder");
}

// The ground of writeOccluderScene and, 2.5 m above it, a flat 2 m cut-out (alphaMode MASK,
// cutoff 0.5) over x, z in [-1, 1] whose 2x2 nearest-filtered base colour texture is a
// checker of solid (alpha 1) and hole (alpha 0) cells: u = (x + 1) / 2 picks the column,
// v = (z + 1) / 2 the row; cell (0, 0) is solid.
constexpr float kCutoutHeight = 2.5f;

std::filesystem::path writeCutoutScene(const test::TempDir& dir) {
    test::AssetBuilder a;
    test::addGround(a);
    const float h = kCutoutHeight;
    const std::vector<float> cut = {-1, h, -1, -1, h, 1, 1, h, 1, 1, h, -1};
    const std::vector<float> uv = {0, 0, 0, 1, 1, 1, 1, 0};
    const std::vector<float> up = {0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0};
    const std::vector<uint32_t> quad = {0, 1, 2, 0, 2, 3};
    const int cp = a.add(cut, test::kFloat, "VEC3", 3);
    a.gltf["accessors"][size_t(cp)]["min"] = {-1, h, -1};
    a.gltf["accessors"][size_t(cp)]["max"] = {1, h, 1};
    a.addPrimitive({{"POSITION", cp},
                    {"NORMAL", a.add(up, test::kFloat, "VEC3", 3)},
                    {"TEXCOORD_0", a.add(uv, test::kFloat, "VEC2", 2)}},
                   a.add(quad, test::kUnsignedInt, "SCALAR", 1));
    Image8 checker = Image8::make(2, 2);
    for (uint32_t i = 0; i < 4; ++i) {
        const bool solid = (i % 2 + i / 2) % 2 == 0;
        for (int c = 0; c < 3; ++c) checker.rgba[i * 4 + c] = 200;
        checker.rgba[i * 4 + 3] = solid ? 255 : 0;
    }
    REQUIRE(writePng(dir.path() / "checker.png", checker).ok());
    a.gltf["images"] = nlohmann::json::array({{{"uri", "checker.png"}}});
    a.gltf["samplers"] = nlohmann::json::array(
        {{{"magFilter", 9728}, {"minFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33071}}});
    a.gltf["textures"] = nlohmann::json::array({{{"source", 0}, {"sampler", 0}}});
    a.gltf["materials"] =
        nlohmann::json::array({{{"doubleSided", true}},
                               {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}},
                                {"alphaMode", "MASK"},
                                {"alphaCutoff", 0.5},
                                {"doubleSided", true}}});
    a.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    a.gltf["meshes"][1]["primitives"][0]["material"] = 1;
    return a.writeGltf(dir.path(), "cutout");
}

// Where the sun's shadow of the cut-out's point (x, kCutoutHeight, z) falls on the ground.
glm::vec3 shadowOnGround(const SceneData& scene, float x, float z) {
    const glm::vec3 sun = render::lightingFor(scene).sun_direction;
    const glm::vec3 p{x, kCutoutHeight, z};
    return p - sun * (kCutoutHeight / sun.y);
}

const render::Camera kOccluderCamera{{-7.0f, 11.0f, -9.0f}, {0.0f, 0.5f, 0.0f}};

// The pixel a world point lands on in a kW x kH view of `camera`.
glm::ivec2 pixelOf(const render::Camera& camera, glm::vec3 world) {
    const glm::mat4 vp =
        render::projectionMatrix(camera, float(kW) / float(kH)) * render::viewMatrix(camera);
    const glm::vec4 clip = vp * glm::vec4(world, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {int((ndc.x * 0.5f + 0.5f) * kW), int((ndc.y * 0.5f + 0.5f) * kH)};
}

double luminance(const Image8& img, glm::ivec2 p) {
    const uint8_t* px = &img.rgba[(size_t(p.y) * img.width + size_t(p.x)) * 4];
    return 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2];
}

// A 3x3 mean, so one pixel's noise decides nothing.
double areaLuminance(const Image8& img, glm::ivec2 p) {
    double sum = 0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) sum += luminance(img, p + glm::ivec2(dx, dy));
    return sum / 9.0;
}

// Pixels within `radius` of a luminance step over `step` in `img`: shadow edges (where a
// 1024-texel PCF map and a hard ray disagree by design) and geometry edges.
std::vector<bool> nearEdges(const Image8& img, int radius, double step) {
    const int w = int(img.width), h = int(img.height);
    std::vector<bool> edge(size_t(w) * h, false), out(size_t(w) * h, false);
    for (int y = 0; y + 1 < h; ++y)
        for (int x = 0; x + 1 < w; ++x) {
            const double l = luminance(img, {x, y});
            if (std::abs(l - luminance(img, {x + 1, y})) > step ||
                std::abs(l - luminance(img, {x, y + 1})) > step)
                edge[size_t(y) * w + x] = true;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (!edge[size_t(y) * w + x]) continue;
            for (int dy = -radius; dy <= radius; ++dy)
                for (int dx = -radius; dx <= radius; ++dx) {
                    const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
                    out[size_t(yy) * w + xx] = true;
                }
        }
    return out;
}

std::unique_ptr<session::RenderSession> rtSession(const std::filesystem::path& scene,
                                                  vk::RayPathRequest path) {
    auto desc = test::sessionDesc(scene, 1, kW, kH);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.device.rt_path = path;
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    return std::move(s.value());
}

Image8 renderTier(session::RenderSession& s, tier::Tier t, const render::Camera& camera,
                  uint32_t frames) {
    session::applyTier(s.renderer(), t);
    return test::renderFrames(s.renderer(), test::requestsFor({camera}, kW, kH), frames).at(0);
}

}  // namespace

TEST_CASE("rt-shadows: the sun shadow of a known occluder is dark, and rays agree with the map") {
    test::TempDir dir;
    auto s = rtSession(writeOccluderScene(dir), vk::RayPathRequest::Auto);
    REQUIRE(s->renderer().rtShadowsAvailable());
    CHECK(s->renderer().rtPath() == vk::RayPath::Query);  // lavapipe 25 has ray queries
    const Image8 raster = renderTier(*s, tier::Tier::Raster, kOccluderCamera, 2);
    const Image8 rays = renderTier(*s, tier::Tier::RtShadows, kOccluderCamera, 2);
    CHECK(s->device().validationMessageCount() == 0);
    // Ground points: one whose ray to the sun passes through the cube (t = 2.2 lands at
    // (-0.72, 1.79, -0.79)), one that no ray from the cube's side can reach.
    const glm::ivec2 shadowed = pixelOf(kOccluderCamera, {-1.5f, 0.0f, -1.8f});
    const glm::ivec2 lit = pixelOf(kOccluderCamera, {2.5f, 0.0f, -2.5f});
    MESSAGE("shadowed pixel " << shadowed.x << "," << shadowed.y << ", lit pixel " << lit.x << ","
                              << lit.y);
    for (const glm::ivec2 p : {shadowed, lit}) {
        REQUIRE(p.x > 1);
        REQUIRE(p.y > 1);
        REQUIRE(p.x < int(kW) - 2);
        REQUIRE(p.y < int(kH) - 2);
    }
    for (const Image8* img : {&raster, &rays}) {
        const double dark = areaLuminance(*img, shadowed), bright = areaLuminance(*img, lit);
        MESSAGE(std::string(img == &rays ? "rays" : "map")
                << ": shadowed " << dark << ", lit " << bright);
        // The sky's ambient still lights the shadow (measured: 127 against 194).
        CHECK(bright > 100.0);
        CHECK(dark < 0.8 * bright);
        CHECK(bright - dark > 40.0);
    }
    // Away from edges (4 px from any luminance step over 6/255) the two agree closely: the
    // map's 4-tap PCF and bias only move the edges.
    const auto edges = nearEdges(raster, 4, 6.0);
    size_t compared = 0, off = 0;
    double sum = 0;
    for (size_t i = 0; i < edges.size(); ++i) {
        if (edges[i]) continue;
        int d = 0;
        for (int c = 0; c < 3; ++c)
            d = std::max(d, std::abs(int(raster.rgba[i * 4 + c]) - int(rays.rgba[i * 4 + c])));
        ++compared;
        sum += d;
        off += d > 8 ? 1 : 0;
    }
    MESSAGE("compared " << compared << " of " << edges.size() << " pixels, mean |d| "
                        << sum / double(compared) << ", over 8: " << off);
    REQUIRE(compared > edges.size() / 2);
    CHECK(sum / double(compared) < 1.0);
    CHECK(double(off) / double(compared) < 0.005);
    // The rays themselves are not the map: the shadow's edge is hard, so somewhere near the
    // edges the images differ.
    CHECK(compareImages(raster, rays, 0).max_diff > 0);
    // The golden (tests/golden/README.md): the goldens' tolerance, a scene the test writes
    // itself, so the arena's generator can change without touching it.
    const auto golden =
        std::filesystem::path(LANTERN_SOURCE_DIR) / "tests" / "golden" / "RtShadowsOccluder.png";
    const auto out = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "golden";
    auto checked = checkGolden(rays, golden, out, {1.0, 0.003, 8});
    CHECK_MESSAGE(checked.ok(), (checked.ok() ? "" : checked.error()));
}

TEST_CASE("rt-shadows: light passes an alpha-masked cut-out's holes as in the shadow map") {
    test::TempDir dir;
    auto s = rtSession(writeCutoutScene(dir), vk::RayPathRequest::Query);
    REQUIRE(s->renderer().rtPath() == vk::RayPath::Query);
    const auto* stats = s->renderer().rtSceneStats();
    REQUIRE(stats != nullptr);
    CHECK(stats->masked_geometries == 1);  // the cut-out; the ground stays opaque
    const Image8 raster = renderTier(*s, tier::Tier::Raster, kOccluderCamera, 2);
    const Image8 rays = renderTier(*s, tier::Tier::RtShadows, kOccluderCamera, 2);
    CHECK(s->device().validationMessageCount() == 0);
    // The shadows of the four cells' centres: (-0.5, -0.5) and (0.5, 0.5) solid, the
    // other two holes; and a ground point no part of the cut-out shades.
    const glm::ivec2 lit = pixelOf(kOccluderCamera, {2.5f, 0.0f, -2.5f});
    struct Cell {
        glm::ivec2 pixel;
        bool solid;
    };
    std::vector<Cell> cells;
    for (const float x : {-0.5f, 0.5f})
        for (const float z : {-0.5f, 0.5f})
            cells.push_back({pixelOf(kOccluderCamera, shadowOnGround(s->scene(), x, z)), x == z});
    for (const Cell& c : cells) {
        REQUIRE(c.pixel.x > 1);
        REQUIRE(c.pixel.y > 1);
        REQUIRE(c.pixel.x < int(kW) - 2);
        REQUIRE(c.pixel.y < int(kH) - 2);
    }
    for (const Image8* img : {&raster, &rays}) {
        const std::string name = img == &rays ? "rays" : "map";
        const double bright = areaLuminance(*img, lit);
        CHECK(bright > 100.0);
        for (const Cell& c : cells) {
            const double l = areaLuminance(*img, c.pixel);
            MESSAGE(name << ": cell at " << c.pixel.x << "," << c.pixel.y << " "
                         << std::string(c.solid ? "solid" : "hole") << " " << l << ", lit "
                         << bright);
            // A hole's ground is lit (the ground's specular varies a little with the
            // view), a solid cell's is in shadow.
            if (c.solid)
                CHECK(bright - l > 40.0);
            else
                CHECK(bright - l < 15.0);
        }
    }
    for (const Cell& c : cells)
        CHECK(std::abs(areaLuminance(rays, c.pixel) - areaLuminance(raster, c.pixel)) < 3.0);
    // Away from edges the rays draw the map's picture, holes included.
    const auto edges = nearEdges(raster, 4, 6.0);
    size_t compared = 0, off = 0;
    double sum = 0;
    for (size_t i = 0; i < edges.size(); ++i) {
        if (edges[i]) continue;
        int d = 0;
        for (int c = 0; c < 3; ++c)
            d = std::max(d, std::abs(int(raster.rgba[i * 4 + c]) - int(rays.rgba[i * 4 + c])));
        ++compared;
        sum += d;
        off += d > 8 ? 1 : 0;
    }
    MESSAGE("compared " << compared << " of " << edges.size() << " pixels, mean |d| "
                        << sum / double(compared) << ", over 8: " << off);
    REQUIRE(compared > edges.size() / 2);
    CHECK(sum / double(compared) < 1.0);
    // Measured 0 of ~50000; opaque cut-outs made 88.
    CHECK(double(off) / double(compared) < 0.001);
    // And these are rays: the hard edges differ from the map's PCF somewhere.
    CHECK(compareImages(raster, rays, 0).max_diff > 0);
}

TEST_CASE("rt-shadows: ray-query candidates and RT-pipeline any-hit alpha-test alike") {
    test::TempDir dir;
    const auto scene = writeCutoutScene(dir);
    auto query = rtSession(scene, vk::RayPathRequest::Query);
    auto pipeline = rtSession(scene, vk::RayPathRequest::Pipeline);
    REQUIRE(query->renderer().rtPath() == vk::RayPath::Query);
    REQUIRE(pipeline->renderer().rtPath() == vk::RayPath::Pipeline);
    const Image8 by_query = renderTier(*query, tier::Tier::RtShadows, kOccluderCamera, 2);
    const Image8 by_pipeline = renderTier(*pipeline, tier::Tier::RtShadows, kOccluderCamera, 2);
    CHECK(query->device().validationMessageCount() == 0);
    CHECK(pipeline->device().validationMessageCount() == 0);
    const CompareResult paths = compareImages(by_query, by_pipeline, 2);
    MESSAGE("query vs pipeline: rmse " << paths.rmse << ", max " << paths.max_diff
                                       << ", share over 2: " << paths.share_over);
    CHECK(paths.rmse < 0.5);
    CHECK(paths.share_over < 0.001);
    // The pipeline path does see the holes: a hole cell's shadow is lit there too.
    const glm::ivec2 hole = pixelOf(kOccluderCamera, shadowOnGround(query->scene(), 0.5f, -0.5f));
    const glm::ivec2 solid = pixelOf(kOccluderCamera, shadowOnGround(query->scene(), -0.5f, -0.5f));
    CHECK(areaLuminance(by_pipeline, hole) - areaLuminance(by_pipeline, solid) > 40.0);
}

TEST_CASE("rt-shadows: ray-query and RT-pipeline paths draw the arena alike, validation silent") {
    const auto scene = test::defaultScene();
    auto query = rtSession(scene, vk::RayPathRequest::Query);
    auto pipeline = rtSession(scene, vk::RayPathRequest::Pipeline);
    REQUIRE(query->renderer().rtPath() == vk::RayPath::Query);
    REQUIRE(pipeline->renderer().rtPath() == vk::RayPath::Pipeline);
    // The pipeline path's device has no ray query feature or extension at all.
    CHECK_FALSE(pipeline->device().info().ray_query);
    const auto& sd = query->scene();
    const render::Camera camera = render::orbitCameras(sd.bounds_min, sd.bounds_max, 1).front();
    const Image8 by_query = renderTier(*query, tier::Tier::RtShadows, camera, 2);
    const Image8 by_pipeline = renderTier(*pipeline, tier::Tier::RtShadows, camera, 2);
    const Image8 raster = renderTier(*query, tier::Tier::Raster, camera, 1);
    CHECK(query->device().validationMessageCount() == 0);
    CHECK(pipeline->device().validationMessageCount() == 0);
    const CompareResult paths = compareImages(by_query, by_pipeline, 2);
    MESSAGE("query vs pipeline: rmse " << paths.rmse << ", max " << paths.max_diff
                                       << ", share over 2: " << paths.share_over);
    CHECK(paths.rmse < 0.5);
    CHECK(paths.share_over < 0.001);
    // The lanterns' point lights are shadowed by rays too: the tier changes the picture.
    const CompareResult tiers = compareImages(raster, by_query, 8);
    MESSAGE("raster vs rt-shadows: rmse " << tiers.rmse << ", share over 8 " << tiers.share_over);
    CHECK(tiers.rmse > 0.5);
    const auto* stats = query->renderer().rtSceneStats();
    REQUIRE(stats != nullptr);
    CHECK(stats->blas_count > 0);
    CHECK(stats->skipped_blended > 0);    // water and lantern glass are left out
    CHECK(stats->masked_geometries > 0);  // leaf_lattice, alpha-tested by the rays
    // The arena's golden at rt-shadows (tests/golden/README.md; the occluder's tolerance:
    // lavapipe draws this static scene the same each run). Regenerated with the arena:
    // tools/approve-goldens.sh after a reviewed change of the scene generator.
    const auto golden =
        std::filesystem::path(LANTERN_SOURCE_DIR) / "tests" / "golden" / "RtShadowsArena.png";
    const auto out = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "golden";
    auto checked = checkGolden(by_query, golden, out, {1.0, 0.003, 8});
    CHECK_MESSAGE(checked.ok(), (checked.ok() ? "" : checked.error()));
}

TEST_CASE("rt-shadows: a device without the features hosts at raster and says why") {
    test::TempDir dir;
    const auto scene = writeOccluderScene(dir);
    auto desc = test::sessionDesc(scene, 1, 64, 64);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.device.hidden.acceleration_structure = true;
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    auto& session = **s;
    CHECK(session.device().rayPath() == vk::RayPath::None);
    CHECK_FALSE(session.renderer().rtShadowsAvailable());
    const auto caps = session::tierCapabilities(session.device().info());
    const auto possible = tier::possibleTiers(caps);
    CHECK(possible[0].possible);
    CHECK_FALSE(possible[1].possible);
    CHECK(possible[1].reason == "no VK_KHR_acceleration_structure");
    const std::string why = session::checkForcedTier(session, tier::Tier::RtShadows);
    CHECK(why.find("rt-shadows is not possible") != std::string::npos);
    CHECK(why.find("no VK_KHR_acceleration_structure") != std::string::npos);
    // Even a cheap rt-shadows cost cannot pick it: the policy falls back to raster.
    tier::TierPolicy policy(caps,
                            {{tier::Tier::Raster, 1.0, 0.0}, {tier::Tier::RtShadows, 1.0, 0.0}});
    const tier::Decision d = policy.decide({});
    CHECK(d.tier == tier::Tier::Raster);
    CHECK(d.reasonLine().find("rt-shadows: no VK_KHR_acceleration_structure") != std::string::npos);
    // It still draws, at raster.
    session::applyTier(session.renderer(), tier::Tier::RtShadows);
    CHECK_FALSE(session.renderer().toggles().rt_shadows);
    const auto img =
        test::renderFrames(session.renderer(), test::requestsFor({kOccluderCamera}, 64, 64));
    CHECK(img.at(0).width == 64);
    CHECK(session.device().validationMessageCount() == 0);

    // Without ray query but with an RT pipeline (the H100's driver): the pipeline path.
    auto nvidia_like = test::sessionDesc(scene, 1, 64, 64);
    nvidia_like.device.ray_tracing = vk::RayTracing::On;
    nvidia_like.device.hidden.ray_query = true;
    auto p = session::RenderSession::create(nvidia_like);
    REQUIRE(p.ok());
    CHECK((*p)->device().rayPath() == vk::RayPath::Pipeline);
    const auto pcaps = tier::possibleTiers(session::tierCapabilities((*p)->device().info()));
    CHECK(pcaps[1].possible);
    CHECK(pcaps[1].path == tier::RtPath::Pipeline);
    CHECK(pcaps[1].reason.find("RT pipeline without ray query") == 0);

    // And with no tier asking for rays, none of the extensions is enabled.
    auto raster_only = test::sessionDesc(scene, 1, 64, 64);
    auto r = session::RenderSession::create(raster_only);
    REQUIRE(r.ok());
    CHECK((*r)->device().rayPath() == vk::RayPath::None);
}

TEST_CASE(
    "rt-shadows: lantern render --tier rt-shadows writes its image, or is refused without rays") {
    test::TempDir dir;
    const std::string exe = test::lanternProgram();
    const auto out = dir.path() / "out";
    const auto ok = test::runProgram(exe + " render --tier rt-shadows --size 160x90 --frames 2 " +
                                     "--validation --out " + out.string());
    INFO(ok.output);
    CHECK(ok.exit_code == 0);
    CHECK(ok.output.find("tier rt-shadows, rays by ray-query") != std::string::npos);
    CHECK(std::filesystem::exists(out / "view0.png"));
    const auto pipe = test::runProgram(exe + " render --tier rt-shadows --rt-path pipeline " +
                                       "--size 160x90 --validation --out " + out.string());
    CHECK(pipe.exit_code == 0);
    CHECK(pipe.output.find("rays by rt-pipeline") != std::string::npos);
    const auto refused =
        test::runProgram("LANTERN_HIDE_FEATURES=acceleration-structure " + exe +
                         " render --tier rt-shadows --size 160x90 --out " + out.string());
    CHECK(refused.exit_code == 2);
    CHECK(refused.output.find("no VK_KHR_acceleration_structure") != std::string::npos);
    const auto caps = test::runProgram(exe + " caps --json --no-calibration --rt-path pipeline");
    REQUIRE(caps.exit_code == 0);
    const auto j = nlohmann::json::parse(caps.output.substr(caps.output.find('{')));
    bool said = false;
    for (const auto& d : j["devices"])
        for (const auto& t : d["tiers"])
            said |= t["tier"] == "rt-shadows" && t["possible"] == true &&
                    t["reason"].get<std::string>().find("RT pipeline without ray query") == 0;
    CHECK(said);
}

TEST_CASE("rt-shadows: a host's warm-up draws the ray pipelines before its first frame") {
    // A host forced to rt-shadows without calibration switches after create(): the frame
    // at rt-shadows that warm-up drew is what compiled the ray shaders, not its frame 0.
    session::GameHostDesc g;
    g.content_dir = test::defaultScene().parent_path();
    g.max_view_width = kW;
    g.max_view_height = kH;
    g.device.quiet = true;
    g.device.ray_tracing = vk::RayTracing::On;
    auto host = session::GameHost::create(g);
    REQUIRE_MESSAGE(host.ok(), (host.ok() ? "" : host.error()));
    render::Renderer& renderer = (*host)->session().renderer();
    REQUIRE(renderer.rtShadowsAvailable());
    CHECK(renderer.nextFrame() == 0);  // nothing shown yet
    CHECK(renderer.rtFramesRecorded() == 1);
    CHECK_FALSE(renderer.toggles().rt_shadows);  // the warm-up put the tier back
    session::applyTier(renderer, tier::Tier::RtShadows);
    const std::vector<session::ViewRect> rects = {{0, 0, kW, kH}};
    (*host)->frame(1.0 / 60.0, rects, nullptr, nullptr);
    (*host)->finish(nullptr);
    CHECK(renderer.rtFramesRecorded() == 2);
    // Without rays there is nothing to warm: raster alone.
    g.device.ray_tracing = vk::RayTracing::Off;
    auto raster = session::GameHost::create(g);
    REQUIRE(raster.ok());
    CHECK((*raster)->session().renderer().rtFramesRecorded() == 0);
}

// A real host process with a thin peer: the frames it streams are drawn at rt-shadows.
TEST_SUITE_BEGIN("multiprocess");

TEST_CASE("rt-shadows: lantern host --tier rt-shadows streams a peer its view, dumped as PNG") {
    const auto dir = test::sessionDir("rt-shadows-host");
    test::Process host(
        test::hostArgs(dir, {"--tier", "rt-shadows", "--no-calibration", "--validation",
                             "--dump-frames", dir.string(), "--dump-every", "3"}),
        dir / "host.log");
    REQUIRE(host.started());
    const uint16_t port = test::listeningPort(host, 90);
    REQUIRE_MESSAGE(port != 0, host.log());
    test::Process peer(
        test::joinArgs(port, dir, "A", {"--bot", "--seconds", "5", "--size", "160x90"}),
        dir / "A.log");
    CHECK_MESSAGE(peer.wait(60) == 0, peer.log());
    host.signal(SIGINT);
    REQUIRE_MESSAGE(host.wait(30) == 0, host.log());
    const std::string log = host.log();
    CHECK(log.find("rays by ray-query") != std::string::npos);
    CHECK(log.find("tier rt-shadows (not calibrated)") != std::string::npos);
    CHECK(log.find("validation error") == std::string::npos);
    CHECK(log.find("validation warning") == std::string::npos);
    size_t pngs = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
        pngs += e.path().extension() == ".png" ? 1 : 0;
    CHECK(pngs >= 1);
}

TEST_SUITE_END();
