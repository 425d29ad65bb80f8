// The reference of the direct light (render::ReferencePass, `lantern render --reference`):
// relMSE and the PFM format on the CPU; the reference cache's keys (a changed shader or scene
// misses); on lavapipe with validation on, an analytic scene (floor, one point light, an
// occluder box) against the closed-form radiance, the arena with many lights against the
// raster path's unshadowed point lights where nothing shadows, and the CLI's errors. Sizes
// stay at or below 320x180, one frame per image.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "GltfTestAssets.h"
#include "GpuTestUtil.h"
#include "OccluderScene.h"
#include "SessionTestUtil.h"
#include "image/HdrImage.h"
#include "render/Camera.h"
#include "session/ReferenceRender.h"
#include "shared/Gpu.h"

using namespace lantern;

namespace {

ImageF filled(uint32_t w, uint32_t h, float v) {
    ImageF image = ImageF::make(w, h);
    for (float& f : image.rgb) f = v;
    return image;
}

// The analytic scene: a 12 m floor at y = 0, a 1 m box floating over [-0.5, 0.5] x [0.5, 1.5]
// x [-0.5, 0.5], both grey (0.8), dielectric, roughness 1, one point light of `intensity` cd
// at (0, 4, 0) with a 12 m range, and a directional light of intensity 0 (no sun).
constexpr glm::vec3 kLight{0.0f, 4.0f, 0.0f};
constexpr float kLightRange = 12.0f;
constexpr float kAlbedo = 0.8f;

std::filesystem::path writeAnalyticScene(const test::TempDir& dir, float intensity,
                                         const std::string& name = "analytic") {
    test::AssetBuilder a;
    test::addGround(a);
    test::addCube(a, {0.0f, 1.0f, 0.0f}, 0.5f);
    a.gltf["materials"] =
        nlohmann::json::array({{{"doubleSided", true},
                                {"pbrMetallicRoughness",
                                 {{"baseColorFactor", {kAlbedo, kAlbedo, kAlbedo, 1.0}},
                                  {"metallicFactor", 0.0},
                                  {"roughnessFactor", 1.0}}}}});
    a.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    a.gltf["meshes"][1]["primitives"][0]["material"] = 0;
    a.gltf["nodes"].push_back({{"translation", {kLight.x, kLight.y, kLight.z}},
                               {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    a.gltf["nodes"].push_back({{"rotation", {-0.5, 0, 0, 0.8660254}},
                               {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
    a.gltf["scenes"] = nlohmann::json::array({{{"nodes", {0, 1, 2, 3}}}});
    a.gltf["extensionsUsed"] = {"KHR_lights_punctual"};
    a.gltf["extensions"] = {
        {"KHR_lights_punctual",
         {{"lights",
           {{{"type", "point"}, {"intensity", intensity}, {"range", kLightRange}},
            {{"type", "directional"}, {"intensity", 0.0}}}}}}};
    return a.writeGltf(dir.path(), name);
}

const render::Camera kCamera{{0.0f, 8.0f, 9.0f}, {0.0f, 0.0f, 0.0f}};

std::unique_ptr<session::RenderSession> referenceSession(const std::filesystem::path& scene,
                                                         uint32_t w, uint32_t h) {
    auto desc = test::sessionDesc(scene, 1, w, h);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.renderer.passes = render::PassKind::Compute;
    desc.renderer.debug_hdr_readback = true;
    desc.renderer.reference_lights = true;  // raster: every light at every pixel, no cap
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    REQUIRE((*s)->renderer().referenceAvailable());
    return std::move(s.value());
}

ImageF drawHdr(session::RenderSession& s, const render::RenderToggles& toggles,
               const render::Camera& camera, uint32_t w, uint32_t h,
               const render::FrameContent& content = {}) {
    s.renderer().setToggles(toggles);
    auto image = session::renderHdr(s, camera, w, h, content);
    REQUIRE_MESSAGE(image.ok(), (image.ok() ? "" : image.error()));
    return std::move(*image);
}

// The world point of pixel p's centre on the floor (y = 0), through the view's inverse as the
// shaders reconstruct it.
glm::vec3 floorPointOf(const render::Camera& camera, glm::ivec2 p, uint32_t w, uint32_t h) {
    const glm::mat4 inv = glm::inverse(render::projectionMatrix(camera, float(w) / float(h)) *
                                       render::viewMatrix(camera));
    const glm::vec2 ndc = (glm::vec2(p) + 0.5f) / glm::vec2(w, h) * 2.0f - 1.0f;
    const glm::vec4 a = inv * glm::vec4(ndc, 0.2f, 1.0f), b = inv * glm::vec4(ndc, 0.9f, 1.0f);
    const glm::vec3 pa = glm::vec3(a) / a.w, pb = glm::vec3(b) / b.w;
    return pa + (pb - pa) * (pa.y / (pa.y - pb.y));
}

glm::ivec2 pixelOf(const render::Camera& camera, glm::vec3 world, uint32_t w, uint32_t h) {
    const glm::mat4 vp =
        render::projectionMatrix(camera, float(w) / float(h)) * render::viewMatrix(camera);
    const glm::vec4 clip = vp * glm::vec4(world, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {int((ndc.x * 0.5f + 0.5f) * float(w)), int((ndc.y * 0.5f + 0.5f) * float(h))};
}

// The point light's radiance toward the eye from the floor at x: Lighting.glsl's inverse
// square in its range window, Pbr.glsl's BRDF (Lambert weighted by 1 - F, GGX specular; at
// roughness 1 GGX is 1/pi), the floor's normal (0, 1, 0).
double analyticRadiance(glm::vec3 x, glm::vec3 eye, float intensity) {
    const glm::dvec3 n{0, 1, 0};
    const glm::dvec3 to_light = glm::dvec3(kLight) - glm::dvec3(x);
    const double d2 = glm::dot(to_light, to_light);
    const double ratio = d2 / (double(kLightRange) * kLightRange);
    const double window = std::clamp(1.0 - ratio * ratio, 0.0, 1.0);
    const double e = intensity * window * window / d2;
    const glm::dvec3 l = glm::normalize(to_light);
    const glm::dvec3 v = glm::normalize(glm::dvec3(eye) - glm::dvec3(x));
    const glm::dvec3 hv = glm::normalize(l + v);
    const double n_dot_l = glm::dot(n, l), n_dot_v = glm::dot(n, v);
    const double f = 0.04 + 0.96 * std::pow(1.0 - std::clamp(glm::dot(hv, v), 0.0, 1.0), 5.0);
    const double alpha = 1.0, k = alpha * 0.5;
    const double d_ggx = 1.0 / M_PI;
    const double gv = n_dot_v / (n_dot_v * (1.0 - k) + k);
    const double gl = n_dot_l / (n_dot_l * (1.0 - k) + k);
    const double vis = gv * gl / (4.0 * n_dot_v * n_dot_l);
    const double diffuse = (1.0 - f) * kAlbedo / M_PI;
    return (diffuse + f * d_ggx * vis) * e * n_dot_l;
}

double luminanceAt(const ImageF& img, glm::ivec2 p) {
    const float* c = img.at(uint32_t(p.x), uint32_t(p.y));
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

}  // namespace

TEST_CASE("relMSE: zero for equal images, the closed form for known ones, masks and sizes") {
    const ImageF ref = filled(4, 2, 1.0f);
    auto same = relMse(ref, ref);
    REQUIRE(same.ok());
    CHECK(*same == 0.0);
    // x = 2 ref everywhere: (2 - 1)^2 / (1 + eps) per channel.
    auto twice = relMse(filled(4, 2, 2.0f), ref);
    REQUIRE(twice.ok());
    CHECK(*twice == doctest::Approx(1.0 / (1.0 + kRelMseEpsilon)));
    // The scale (exposure) multiplies both: (2s - s)^2 / (s^2 + eps).
    auto scaled = relMse(filled(4, 2, 2.0f), ref, 0.1);
    REQUIRE(scaled.ok());
    CHECK(*scaled == doctest::Approx(0.01 / (0.01 + kRelMseEpsilon)));
    // One pixel off by 1 in one channel of a black reference: 1 / eps / (pixels * 3).
    ImageF one = filled(4, 2, 0.0f);
    one.rgb[5] = 1.0f;  // pixel 1, blue
    auto black = relMse(one, filled(4, 2, 0.0f));
    REQUIRE(black.ok());
    CHECK(*black == doctest::Approx(1.0 / kRelMseEpsilon / 24.0));
    // A mask keeps only its pixels: pixel 1 alone.
    std::vector<bool> mask(8, false);
    mask[1] = true;
    auto masked = relMse(one, filled(4, 2, 0.0f), 1.0, kRelMseEpsilon, &mask);
    REQUIRE(masked.ok());
    CHECK(*masked == doctest::Approx(1.0 / kRelMseEpsilon / 3.0));
    std::vector<bool> none(8, false);
    CHECK_FALSE(relMse(one, ref, 1.0, kRelMseEpsilon, &none).ok());
    auto mismatch = relMse(filled(3, 2, 1.0f), ref);
    REQUIRE_FALSE(mismatch.ok());
    CHECK(mismatch.error().find("3x2 vs reference 4x2") != std::string::npos);
}

TEST_CASE("PFM: written bottom row first with a little-endian header, read back the same") {
    test::TempDir dir;
    ImageF image = ImageF::make(2, 3);
    for (size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = float(i) * 0.25f - 1.0f;
    const auto path = dir.path() / "x.pfm";
    REQUIRE(writePfm(path, image).ok());
    std::ifstream in(path, std::ios::binary);
    std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const std::string header = "PF\n2 3\n-1.0\n";
    REQUIRE(bytes.size() == header.size() + 2 * 3 * 3 * 4);
    CHECK(bytes.substr(0, header.size()) == header);
    float first = 0.0f;  // the file's first texel is the image's bottom-left one
    std::memcpy(&first, bytes.data() + header.size(), 4);
    CHECK(first == image.at(0, 2)[0]);
    auto back = readPfm(path);
    REQUIRE(back.ok());
    CHECK(back->width == 2);
    CHECK(back->height == 3);
    CHECK(back->rgb == image.rgb);
    test::writeText(dir.path() / "bad.pfm", "P6\n2 2\n255\n");
    auto bad = readPfm(dir.path() / "bad.pfm");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.error().find("not a colour PFM") != std::string::npos);
}

TEST_CASE("reference cache: keys name shaders, scene, camera, size and spp, a change misses") {
    test::TempDir dir;
    const session::ReferenceCache cache(dir.path() / "refs");
    session::ReferenceKey key;
    key.shaders = session::referenceShaderHash();
    CHECK(key.shaders != 0);
    CHECK(key.shaders == session::referenceShaderHash());  // stable in a build
    auto scene = session::sceneFileHash(writeAnalyticScene(dir, 40.0f));
    REQUIRE(scene.ok());
    key.scene = *scene;
    key.camera = kCamera;
    CHECK_FALSE(cache.load(key).has_value());
    const ImageF image = filled(key.width, key.height, 0.5f);
    REQUIRE(cache.store(key, image).ok());
    auto hit = cache.load(key);
    REQUIRE(hit.has_value());
    CHECK(hit->rgb == image.rgb);
    CHECK(std::filesystem::exists(cache.pathOf(key)));
    // A changed shader (its SPIR-V hash), scene, camera, size or spp is another file.
    session::ReferenceKey other = key;
    other.shaders ^= 1;
    CHECK_FALSE(cache.load(other).has_value());
    other = key;
    other.scene ^= 1;
    CHECK_FALSE(cache.load(other).has_value());
    other = key;
    other.camera.eye.x += 0.01f;
    CHECK_FALSE(cache.load(other).has_value());
    other = key;
    other.spp = 1;
    CHECK_FALSE(cache.load(other).has_value());
    // The scene hash sees the glTF (a light's intensity) and the files it names (the .bin).
    auto brighter = session::sceneFileHash(writeAnalyticScene(dir, 41.0f));
    REQUIRE(brighter.ok());
    CHECK(*brighter != *scene);
    auto again = session::sceneFileHash(writeAnalyticScene(dir, 40.0f));
    REQUIRE(again.ok());
    CHECK(*again == *scene);
    {
        std::fstream bin(dir.path() / "analytic.bin",
                         std::ios::in | std::ios::out | std::ios::binary);
        bin.seekp(0);
        bin.put('\x7f');
    }
    auto changed_bin = session::sceneFileHash(dir.path() / "analytic.gltf");
    REQUIRE(changed_bin.ok());
    CHECK(*changed_bin != *scene);
    auto missing = session::sceneFileHash(dir.path() / "nope.gltf");
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().find("nope.gltf") != std::string::npos);
}

TEST_CASE("reference: a floor lit by one point light matches the closed form, its shadow dark") {
    constexpr uint32_t kW = 320, kH = 180;
    constexpr float kIntensity = 40.0f;
    test::TempDir dir;
    auto s = referenceSession(writeAnalyticScene(dir, kIntensity), kW, kH);
    render::RenderToggles on;
    on.reference = true;
    render::RenderToggles off = on;
    off.point_lights = false;  // the sky's ambient alone: the difference is the point light
    render::RenderToggles no_rays = on;
    no_rays.reference_no_visibility = true;
    const ImageF lit = drawHdr(*s, on, kCamera, kW, kH);
    const ImageF ambient = drawHdr(*s, off, kCamera, kW, kH);
    const ImageF unshadowed = drawHdr(*s, no_rays, kCamera, kW, kH);
    auto light = [&](const ImageF& img, glm::ivec2 p) {
        return luminanceAt(img, p) - luminanceAt(ambient, p);
    };
    // Lit floor points around the box, clear of its shadow (|x|, |z| < 0.8 under the light).
    for (const glm::vec3 at : {glm::vec3(3, 0, 2), glm::vec3(-2.5f, 0, -1), glm::vec3(2, 0, -3),
                               glm::vec3(-3, 0, 3), glm::vec3(0, 0, 3)}) {
        const glm::ivec2 p = pixelOf(kCamera, at, kW, kH);
        const glm::vec3 x = floorPointOf(kCamera, p, kW, kH);
        const double want = analyticRadiance(x, kCamera.eye, kIntensity);
        const double got = light(lit, p);
        INFO("floor (" << x.x << ", " << x.z << ") pixel " << p.x << "," << p.y << ": " << got
                       << " vs analytic " << want);
        // 2 %: the G-buffer's sRGB albedo (8 bits) and the half-float HDR target.
        CHECK(got == doctest::Approx(want).epsilon(0.02));
        CHECK(light(unshadowed, p) == doctest::Approx(got).epsilon(1e-3));
    }
    // Under the box: the light's own ray is blocked, though the light reaches there unblocked.
    for (const glm::vec3 at :
         {glm::vec3(0.3f, 0, 0.3f), glm::vec3(-0.3f, 0, 0.35f), glm::vec3(0, 0, 0.4f)}) {
        const glm::ivec2 p = pixelOf(kCamera, at, kW, kH);
        const glm::vec3 x = floorPointOf(kCamera, p, kW, kH);
        const double want = analyticRadiance(x, kCamera.eye, kIntensity);
        INFO("shadowed floor (" << x.x << ", " << x.z << "): " << light(lit, p) << ", without rays "
                                << light(unshadowed, p) << ", analytic " << want);
        CHECK(std::abs(light(lit, p)) < 0.01 * want);
        CHECK(light(unshadowed, p) == doctest::Approx(want).epsilon(0.02));
    }
    CHECK(s->device().validationMessageCount() == 0);
}

TEST_CASE("reference: drawn once, then read from the cache, a changed scene drawn again") {
    test::TempDir dir;
    const session::ReferenceCache cache(dir.path() / "refs");
    const uint32_t w = session::kReferenceWidth, h = session::kReferenceHeight;
    ImageF first_image;
    {
        auto s = referenceSession(writeAnalyticScene(dir, 40.0f), w, h);
        auto key = session::referenceKeyFor(*s, kCamera);
        REQUIRE(key.ok());
        auto first = session::referenceImage(*s, *key, &cache);
        REQUIRE_MESSAGE(first.ok(), (first.ok() ? "" : first.error()));
        CHECK_FALSE(first->cached);
        auto second = session::referenceImage(*s, *key, &cache);
        REQUIRE(second.ok());
        CHECK(second->cached);
        CHECK(second->image.rgb == first->image.rgb);
        first_image = first->image;
        // relMSE of raster against it: its point light has no shadow (the box's is missing).
        auto e = session::relmseAgainstReference(*s, tier::Tier::Raster, *key, first->image);
        REQUIRE(e.ok());
        CHECK(*e > 0.0);
        CHECK(s->device().validationMessageCount() == 0);
    }
    auto s = referenceSession(writeAnalyticScene(dir, 80.0f), w, h);
    auto key = session::referenceKeyFor(*s, kCamera);
    REQUIRE(key.ok());
    auto redrawn = session::referenceImage(*s, *key, &cache);
    REQUIRE(redrawn.ok());
    CHECK_FALSE(redrawn->cached);
    CHECK(redrawn->image.rgb != first_image.rgb);
}

TEST_CASE("reference: the arena's lights as the raster path shades them, where none is shadowed") {
    constexpr uint32_t kW = 160, kH = 90;
    auto s = referenceSession(test::defaultScene(), kW, kH);
    const SceneData& scene = s->scene();
    const render::Camera camera = render::orbitCameras(scene.bounds_min, scene.bounds_max, 1)[0];
    // Dynamic lights (fireflies) on top of the arena's own: the reference takes both.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<gpu::LightGpu> lights;
    for (int i = 0; i < 48; ++i) {
        const glm::vec3 p =
            glm::mix(scene.bounds_min, scene.bounds_max, glm::vec3(u(rng), 0, u(rng)));
        lights.push_back({glm::vec4(p.x, 0.5f + 2.5f * u(rng), p.z, 6.0f),
                          glm::vec4(1.0f, 0.8f, 0.3f, 1.0f + 4.0f * u(rng)),
                          glm::vec4(0, -1, 0, float(LANTERN_LIGHT_POINT)), glm::vec4(0)});
    }
    render::FrameContent content;
    content.lights = lights;
    render::RenderToggles ref;
    ref.reference = true;
    render::RenderToggles ref_no_rays = ref;
    ref_no_rays.reference_no_visibility = true;
    const ImageF reference = drawHdr(*s, ref, camera, kW, kH, content);
    const ImageF unshadowed = drawHdr(*s, ref_no_rays, camera, kW, kH, content);
    const ImageF raster = drawHdr(*s, {}, camera, kW, kH, content);
    // Unshadowed pixels: no ray of the reference was blocked (its sum is the same to the bit).
    std::vector<bool> mask(size_t(kW) * kH);
    size_t kept = 0;
    for (size_t p = 0; p < mask.size(); ++p) {
        mask[p] = reference.rgb[p * 3] == unshadowed.rgb[p * 3] &&
                  reference.rgb[p * 3 + 1] == unshadowed.rgb[p * 3 + 1] &&
                  reference.rgb[p * 3 + 2] == unshadowed.rgb[p * 3 + 2];
        kept += mask[p] ? 1 : 0;
    }
    INFO(kept << " of " << mask.size() << " pixels unshadowed");
    REQUIRE(kept > mask.size() / 10);
    const double exposure = s->renderer().desc().exposure;
    auto same = relMse(raster, reference, exposure, kRelMseEpsilon, &mask);
    REQUIRE(same.ok());
    auto all = relMse(raster, reference, exposure);
    REQUIRE(all.ok());
    INFO("relMSE raster vs reference: unshadowed " << *same << ", all pixels " << *all);
    // Measured 4.9e-5 (half floats, the shadow map's edges); the reference's attenuation 10 %
    // low gave 3.7e-4, one light a cluster 2.4e-2.
    constexpr double kSameLight = 1.5e-4;
    CHECK(*same < kSameLight);
    CHECK(*all > *same);  // shadows are what the raster point lights miss
    // It notices missing light: raster with each cluster cut to one light fails it.
    auto capped_desc = test::sessionDesc(test::defaultScene(), 1, kW, kH);
    capped_desc.renderer.passes = render::PassKind::Compute;
    capped_desc.renderer.debug_hdr_readback = true;
    capped_desc.renderer.cluster_light_cap = 1;
    auto capped = session::RenderSession::create(capped_desc);
    REQUIRE(capped.ok());
    const ImageF few = drawHdr(**capped, {}, camera, kW, kH, content);
    auto missing = relMse(few, reference, exposure, kRelMseEpsilon, &mask);
    REQUIRE(missing.ok());
    INFO("capped at one light a cluster: " << *missing);
    CHECK(*missing > kSameLight);
    CHECK(s->device().validationMessageCount() == 0);
    CHECK((*capped)->device().validationMessageCount() == 0);
}

TEST_CASE("lantern render --reference: errors name the flag, it writes a PNG and an HDR .pfm") {
    test::TempDir dir;
    const std::string exe = test::lanternProgram();
    const std::string scene = writeAnalyticScene(dir, 40.0f).string();
    const std::string base = exe + " render --scene " + scene + " --size 64x36 ";
    struct Bad {
        std::string args, says;
    };
    for (const Bad& b :
         {Bad{"--reference --spp 0", "--spp 0: must be between 1 and 65536"},
          Bad{"--reference --spp many", "--spp 'many': not a whole number"},
          Bad{"--spp 8", "--spp: only with --reference"},
          Bad{"--reference --tier rt-shadows", "--reference: draws its own light"}}) {
        const auto r = test::runProgram(base + b.args);
        INFO(b.args << ": " << r.output);
        CHECK(r.exit_code == 2);
        CHECK(r.output.find(b.says) != std::string::npos);
    }
    // A device that traces only by RT pipeline (the H100's driver) draws it too; one with no
    // ray tracing at all is refused with the reason.
    const auto pipeline = test::runProgram(base +
                                           "--reference --rt-path pipeline --validation "
                                           "--out " +
                                           (dir.path() / "p").string());
    INFO(pipeline.output);
    CHECK(pipeline.exit_code == 0);
    CHECK(std::filesystem::exists(dir.path() / "p" / "view0.pfm"));
    const auto none = test::runProgram("LANTERN_HIDE_FEATURES=acceleration-structure " + base +
                                       "--reference --out " + (dir.path() / "n").string());
    INFO(none.output);
    CHECK(none.exit_code == 2);
    CHECK(none.output.find("--reference: needs a device that traces rays") != std::string::npos);

    const auto out = dir.path() / "out";
    const auto ok =
        test::runProgram(exe + " render --scene " + scene +
                         " --size 160x90 --reference --spp 1 --validation --out " + out.string());
    INFO(ok.output);
    REQUIRE(ok.exit_code == 0);
    CHECK(std::filesystem::exists(out / "view0.png"));
    auto pfm = readPfm(out / "view0.pfm");
    REQUIRE_MESSAGE(pfm.ok(), (pfm.ok() ? "" : pfm.error()));
    CHECK(pfm->width == 160);
    CHECK(pfm->height == 90);
    double sum = 0;
    for (float f : pfm->rgb) sum += f;
    CHECK(sum > 0.0);
}
