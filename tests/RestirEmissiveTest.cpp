// Emissive triangles as lights (render/EmissiveTriangles.h) in restir-di and the reference, on
// an analytic scene: a floor lit only by one emissive square 1 m over it, facing down. The
// irradiance under its centre has a closed form (a point below the shared corner of four
// rectangles, the rectangle-to-point form factor); the floor's radiance toward the eye is
// that integral weighted by Pbr.glsl's BRDF, which a 64 x 64 midpoint rule over the square
// computes to < 0.1 % (checked against the closed form first). ReSTIR without reuse (mean over
// frames), its brute-force mode and the reference (256 samples by power) match it. Linear
// images: the ReSTIR image itself; the reference's HDR minus the same scene's with the
// square dark (the sky's ambient, the same in both). 160x90, validation on.
#include <doctest/doctest.h>

#include <cmath>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "GltfTestAssets.h"
#include "GpuTestUtil.h"
#include "OccluderScene.h"
#include "image/HdrImage.h"
#include "render/AliasTable.h"
#include "render/Camera.h"
#include "render/EmissiveTriangles.h"
#include "render/SceneLighting.h"
#include "scene/GltfLoader.h"
#include "session/ReferenceRender.h"

using namespace lantern;

namespace {

constexpr uint32_t kW = 160, kH = 90;
constexpr float kHeight = 1.0f;    // the square's height over the floor
constexpr float kHalf = 0.5f;      // its half side
constexpr float kRadiance = 3.0f;  // emissive factor 1 x KHR_materials_emissive_strength 3

// A 12 m white floor (dielectric, roughness 1) and the emissive square, its front face (glTF
// winding) down; a directional light of intensity 0: no sun.
std::filesystem::path writeEmitterScene(const test::TempDir& dir, float strength,
                                        const std::string& name) {
    test::AssetBuilder a;
    test::addGround(a);
    const std::vector<uint32_t> quad = {0, 1, 2, 0, 2, 3};
    const float h = kHeight, s = kHalf;
    const std::vector<float> square = {-s, h, -s, s, h, -s, s, h, s, -s, h, s};
    const std::vector<float> down = {0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1, 0};
    const int sp = a.add(square, test::kFloat, "VEC3", 3);
    a.gltf["accessors"][size_t(sp)]["min"] = {-s, h, -s};
    a.gltf["accessors"][size_t(sp)]["max"] = {s, h, s};
    a.addPrimitive({{"POSITION", sp}, {"NORMAL", a.add(down, test::kFloat, "VEC3", 3)}},
                   a.add(quad, test::kUnsignedInt, "SCALAR", 1));
    a.gltf["materials"] = nlohmann::json::array(
        {{{"pbrMetallicRoughness",
           {{"baseColorFactor", {1.0, 1.0, 1.0, 1.0}},
            {"metallicFactor", 0.0},
            {"roughnessFactor", 1.0}}}},
         {{"pbrMetallicRoughness", {{"baseColorFactor", {0.0, 0.0, 0.0, 1.0}}}},
          {"emissiveFactor", {1.0, 1.0, 1.0}},
          {"extensions",
           {{"KHR_materials_emissive_strength", {{"emissiveStrength", strength}}}}}}});
    a.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    a.gltf["meshes"][1]["primitives"][0]["material"] = 1;
    a.gltf["nodes"].push_back({{"rotation", {-0.5, 0, 0, 0.8660254}},
                               {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    a.gltf["scenes"] = nlohmann::json::array({{{"nodes", {0, 1, 2}}}});
    a.gltf["extensionsUsed"] = {"KHR_lights_punctual", "KHR_materials_emissive_strength"};
    a.gltf["extensions"] = {
        {"KHR_lights_punctual", {{"lights", {{{"type", "directional"}, {"intensity", 0.0}}}}}}};
    return a.writeGltf(dir.path(), name);
}

// Looking at the floor under the square from below its height (the square never hides it).
const render::Camera kCamera{{0.0f, 0.9f, 2.5f}, {0.0f, 0.0f, 0.0f}};

// The closed form: irradiance at the floor point under the square's centre, per unit
// radiance: 4 rectangles a x a at height h seen from below their shared corner,
// E = L pi F, F = (1 / 2 pi) [X atan(Y) / ... ] (the point-to-parallel-rectangle form factor).
double irradianceUnderCentre() {
    const double a = kHalf / kHeight, b = kHalf / kHeight;
    const double sa = std::sqrt(1.0 + a * a), sb = std::sqrt(1.0 + b * b);
    const double f = (a / sa * std::atan(b / sa) + b / sb * std::atan(a / sb)) / (2.0 * M_PI);
    return M_PI * 4.0 * f;
}

// Pbr.glsl's shadeLight for the floor (normal +y, albedo 1, f0 0.04, roughness 1: GGX is
// 1/pi) per unit irradiance e along l; `brdf` false: the cosine alone (irradiance).
double floorResponse(const glm::dvec3& l, const glm::dvec3& v, bool brdf) {
    const double n_dot_l = l.y;
    if (n_dot_l <= 0.0) return 0.0;
    if (!brdf) return n_dot_l;
    const glm::dvec3 hv = glm::normalize(l + v);
    const double n_dot_v = std::max(v.y, 1e-4);
    const double f = 0.04 + 0.96 * std::pow(1.0 - std::clamp(glm::dot(hv, v), 0.0, 1.0), 5.0);
    const double k = 0.5;
    const double gv = n_dot_v / (n_dot_v * (1.0 - k) + k);
    const double gl = n_dot_l / (n_dot_l * (1.0 - k) + k);
    const double vis = gv * gl / std::max(4.0 * n_dot_v * n_dot_l, 1e-4);
    return ((1.0 - f) / M_PI + f / M_PI * vis) * n_dot_l;
}

// The square's light at floor point x toward `eye` (per unit radiance): the midpoint rule.
double squareIntegral(glm::dvec3 x, glm::dvec3 eye, bool brdf) {
    constexpr int kN = 64;
    const double cell = 2.0 * kHalf / kN;
    const glm::dvec3 v = glm::normalize(eye - x);
    double sum = 0.0;
    for (int i = 0; i < kN; ++i)
        for (int j = 0; j < kN; ++j) {
            const glm::dvec3 q{-kHalf + (i + 0.5) * cell, kHeight, -kHalf + (j + 0.5) * cell};
            const glm::dvec3 to = q - x;
            const double d2 = glm::dot(to, to);
            const glm::dvec3 l = to / std::sqrt(d2);
            const double cos_light = l.y;  // the emitter faces -y
            sum += floorResponse(l, v, brdf) * cos_light / d2 * cell * cell;
        }
    return sum;
}

glm::vec3 floorPointOf(glm::ivec2 p) {
    const glm::mat4 inv = glm::inverse(render::projectionMatrix(kCamera, float(kW) / float(kH)) *
                                       render::viewMatrix(kCamera));
    const glm::vec2 ndc = (glm::vec2(p) + 0.5f) / glm::vec2(kW, kH) * 2.0f - 1.0f;
    const glm::vec4 a = inv * glm::vec4(ndc, 0.2f, 1.0f), b = inv * glm::vec4(ndc, 0.9f, 1.0f);
    const glm::vec3 pa = glm::vec3(a) / a.w, pb = glm::vec3(b) / b.w;
    return pa + (pb - pa) * (pa.y / (pa.y - pb.y));
}

double lum(const float* c) {
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}
double lum(const glm::vec4& c) {
    return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

std::unique_ptr<session::RenderSession> emitterSession(const std::filesystem::path& scene) {
    auto desc = test::sessionDesc(scene, 1, kW, kH);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.renderer.passes = render::PassKind::Compute;
    desc.renderer.debug_hdr_readback = true;
    desc.renderer.debug_restir_readback = true;
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    REQUIRE((*s)->renderer().referenceAvailable());
    REQUIRE((*s)->renderer().restirAvailable());
    return std::move(s.value());
}

std::vector<glm::vec4> restirImage(render::Renderer& renderer) {
    auto views = test::requestsFor({kCamera}, kW, kH);
    views[0].readback = false;
    views[0].read_restir = true;
    std::vector<glm::vec4> out;
    const auto keep = [&](const render::CompletedFrame& f) {
        for (const auto& img : f.restir) out = img.texels;
    };
    renderer.render(views, keep, {});
    renderer.flush(keep);
    REQUIRE(out.size() == size_t(kW) * kH);
    return out;
}

ImageF referenceHdr(session::RenderSession& s, uint32_t spp) {
    render::RenderToggles t;
    t.reference = true;
    t.reference_spp = spp;
    s.renderer().setToggles(t);
    auto image = session::renderHdr(s, kCamera, kW, kH);
    REQUIRE_MESSAGE(image.ok(), (image.ok() ? "" : image.error()));
    return std::move(*image);
}

// The floor pixels under the square (|x|, |z| < 0.35), with their analytic values.
struct Probe {
    size_t index;
    double want;
};
std::vector<Probe> probes() {
    std::vector<Probe> out;
    for (int y = 0; y < int(kH); ++y)
        for (int x = 0; x < int(kW); ++x) {
            const glm::vec3 w = floorPointOf({x, y});
            if (std::abs(w.x) > 0.35f || std::abs(w.z) > 0.35f) continue;
            out.push_back({size_t(y) * kW + size_t(x),
                           kRadiance * squareIntegral(w, glm::dvec3(kCamera.eye), true)});
        }
    return out;
}

}  // namespace

TEST_CASE("emissive triangles: collected in world space with area, front face and emission") {
    test::TempDir dir;
    auto scene = loadGltf(writeEmitterScene(dir, kRadiance, "emitter"));
    REQUIRE_MESSAGE(scene.ok(), (scene.ok() ? "" : scene.error()));
    const auto triangles = render::collectEmissiveTriangles(*scene);
    REQUIRE(triangles.size() == 2);  // the floor does not emit
    double area = 0.0;
    for (const auto& t : triangles) {
        area += t.p0_area.w;
        const glm::vec3 n = glm::cross(glm::vec3(t.e1), glm::vec3(t.e2));
        CHECK(n.y < 0.0f);  // the front face looks down
        CHECK(t.p0_area.y == doctest::Approx(kHeight));
        CHECK(t.emission.r == doctest::Approx(kRadiance));
        CHECK(t.emission.w == 0.0f);  // one-sided
        CHECK(render::emissivePower(t) == doctest::Approx(0.25 * kRadiance * t.p0_area.w));
    }
    CHECK(area == doctest::Approx(4.0 * kHalf * kHalf));
    CHECK(triangles[0].e1.w == doctest::Approx(0.5));  // the power CDF: two equal halves
    CHECK(triangles[1].e1.w == 1.0f);
    CHECK(render::lightingFor(*scene).emissive_triangles.size() == 2);
}

TEST_CASE("emissive triangles: the arena's lanterns") {
    auto scene = loadGltf(test::defaultScene());
    REQUIRE_MESSAGE(scene.ok(), (scene.ok() ? "" : scene.error()));
    const render::SceneLighting lighting = render::lightingFor(*scene);
    double area = 0.0, power = 0.0, point_power = 0.0;
    for (const auto& t : lighting.emissive_triangles) {
        area += t.p0_area.w;
        power += render::emissivePower(t);
    }
    for (const auto& l : lighting.lights) point_power += render::lightPower(l);
    MESSAGE("arena: " << lighting.emissive_triangles.size() << " emissive triangles ("
                      << lighting.emissive_triangles.size() * sizeof(gpu::EmissiveTriangleGpu)
                      << " bytes), " << area << " m^2, power share "
                      << power / (power + point_power) << " beside " << lighting.lights.size()
                      << " point lights");
    CHECK(!lighting.emissive_triangles.empty());
    CHECK(power > 0.0);
}

TEST_CASE("restir-di and the reference: a floor under an emissive square matches the closed form") {
    // The quadrature against the closed form (cosine only, under the centre).
    const double closed = irradianceUnderCentre();
    const double numeric = squareIntegral({0, 0, 0}, {0, 0.9, 2.5}, false);
    MESSAGE("irradiance under the square per unit radiance: closed form " << closed << ", midpoint "
                                                                          << numeric);
    REQUIRE(numeric == doctest::Approx(closed).epsilon(1e-3));

    test::TempDir dir;
    const auto want = probes();
    REQUIRE(want.size() > 30);
    auto lit = emitterSession(writeEmitterScene(dir, kRadiance, "lit"));
    render::Renderer& r = lit->renderer();
    const auto patch = [&](auto value) {  // mean over the probes of value(i) / want
        double got = 0.0, expect = 0.0, worst = 0.0;
        for (const Probe& p : want) {
            got += value(p.index);
            expect += p.want;
            worst = std::max(worst, std::abs(value(p.index) / p.want - 1.0));
        }
        return std::pair{got / expect, worst};
    };

    // ReSTIR without reuse: the mean of 32 frames (each frame's estimate is unbiased).
    render::RenderToggles t;
    t.restir_di = true;
    t.restir_temporal = false;
    t.restir_spatial_passes = 0;
    r.setToggles(t);
    constexpr uint32_t kFrames = 32;
    std::vector<double> mean(size_t(kW) * kH, 0.0);
    for (uint32_t f = 0; f < kFrames; ++f) {
        const auto img = restirImage(r);
        for (size_t i = 0; i < img.size(); ++i) mean[i] += lum(img[i]) / kFrames;
    }
    const auto [restir_ratio, restir_worst] = patch([&](size_t i) { return mean[i]; });
    t.restir_brute_force = true;
    r.setToggles(t);
    const auto brute = restirImage(r);
    const auto [brute_ratio, brute_worst] = patch([&](size_t i) { return lum(brute[i]); });

    // The reference, less the same scene's with the square dark (the sky's ambient).
    const ImageF ref_lit = referenceHdr(*lit, 256);
    CHECK(lit->device().validationMessageCount() == 0);
    lit.reset();
    auto dark = emitterSession(writeEmitterScene(dir, 0.0f, "dark"));
    const ImageF ref_dark = referenceHdr(*dark, 1);
    const auto ref_at = [&](size_t i) {
        const uint32_t x = uint32_t(i % kW), y = uint32_t(i / kW);
        return lum(ref_lit.at(x, y)) - lum(ref_dark.at(x, y));
    };
    const auto [ref_ratio, ref_worst] = patch(ref_at);
    MESSAGE("emissive square, " << want.size() << " floor pixels, mean / analytic (worst pixel): "
                                << "ReSTIR no reuse, mean of 32 frames " << restir_ratio << " ("
                                << restir_worst << "); brute force " << brute_ratio << " ("
                                << brute_worst << "); reference 256 spp " << ref_ratio << " ("
                                << ref_worst << ")");
    // Unbiased estimators: the patch means within 2 % (half floats, 16 per triangle / 256 by power
    // per pixel, 32 one-sample frames); single pixels within 15 %.
    CHECK(restir_ratio == doctest::Approx(1.0).epsilon(0.02));
    CHECK(brute_ratio == doctest::Approx(1.0).epsilon(0.02));
    CHECK(ref_ratio == doctest::Approx(1.0).epsilon(0.02));
    CHECK(restir_worst < 0.15);
    CHECK(brute_worst < 0.15);
    CHECK(ref_worst < 0.15);
    CHECK(dark->device().validationMessageCount() == 0);
}
