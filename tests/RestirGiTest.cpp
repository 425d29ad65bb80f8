// restir-gi (RenderToggles::restir_gi, RestirGiPass) on the real device (lavapipe 25 has ray
// queries): a wall that no light reaches directly gets one bounce off a lit floor, as much as
// a brute-force estimate (many cosine rays, every light) says; with a still camera each
// frame's error against that estimate falls as reservoirs accumulate; rays that leave the
// scene bring the sky (an open floor's indirect light is the sky's irradiance / π, a closed
// box's is 0). Images are the GI image itself (diffuse indirect light per unit albedo, linear
// RGBA16F, read back). 160x90, at most 32 frames a case; validation on.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "GltfTestAssets.h"
#include "GpuTestUtil.h"
#include "image/HdrImage.h"
#include "render/Ibl.h"
#include "render/SceneLighting.h"
#include "session/TierCalibration.h"

using namespace lantern;

namespace {

constexpr uint32_t kW = 160, kH = 90;
constexpr double kPi = 3.14159265358979;
using Texels = std::vector<glm::vec4>;

struct Mesh {
    std::vector<float> pos, nrm;
    std::vector<uint32_t> idx;
    // A quad of corners a, b, c, d (counter-clockwise seen from `n`'s side).
    void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 n) {
        const uint32_t base = uint32_t(pos.size() / 3);
        for (const glm::vec3& p : {a, b, c, d}) {
            pos.insert(pos.end(), {p.x, p.y, p.z});
            nrm.insert(nrm.end(), {n.x, n.y, n.z});
        }
        idx.insert(idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
    // An axis-aligned box's six faces, normals out (double-sided material: seen from inside
    // too).
    void box(glm::vec3 lo, glm::vec3 hi) {
        quad({lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z},
             {0, -1, 0});
        quad({lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z}, {hi.x, hi.y, lo.z},
             {0, 1, 0});
        quad({lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, lo.y, lo.z},
             {0, 0, -1});
        quad({lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z},
             {0, 0, 1});
        quad({lo.x, lo.y, lo.z}, {lo.x, lo.y, hi.z}, {lo.x, hi.y, hi.z}, {lo.x, hi.y, lo.z},
             {-1, 0, 0});
        quad({hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z},
             {1, 0, 0});
    }
};

// One primitive of `m` in a white (0.8), fully rough, dielectric, double-sided material; with
// `no_sun` a directional light of intensity 0 (the sun off, the night sky).
std::filesystem::path writeScene(const test::TempDir& dir, const Mesh& m, bool no_sun,
                                 const std::string& name) {
    test::AssetBuilder a;
    const int p = a.add(m.pos, test::kFloat, "VEC3", 3);
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (size_t i = 0; i < m.pos.size(); i += 3) {
        const glm::vec3 v{m.pos[i], m.pos[i + 1], m.pos[i + 2]};
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
    }
    a.gltf["accessors"][size_t(p)]["min"] = {lo.x, lo.y, lo.z};
    a.gltf["accessors"][size_t(p)]["max"] = {hi.x, hi.y, hi.z};
    a.addPrimitive({{"POSITION", p}, {"NORMAL", a.add(m.nrm, test::kFloat, "VEC3", 3)}},
                   a.add(m.idx, test::kUnsignedInt, "SCALAR", 1));
    a.gltf["materials"] = nlohmann::json::array({{{"doubleSided", true},
                                                  {"pbrMetallicRoughness",
                                                   {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}},
                                                    {"metallicFactor", 0.0},
                                                    {"roughnessFactor", 1.0}}}}});
    a.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    if (no_sun) {
        a.gltf["nodes"].push_back({{"rotation", {-0.7071068, 0, 0, 0.7071068}},
                                   {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
        a.gltf["scenes"][0]["nodes"].push_back(a.gltf["nodes"].size() - 1);
        a.gltf["extensionsUsed"] = {"KHR_lights_punctual"};
        a.gltf["extensions"] = {
            {"KHR_lights_punctual", {{"lights", {{{"type", "directional"}, {"intensity", 0.0}}}}}}};
    }
    return a.writeGltf(dir.path(), name);
}

// A 12 m floor, a 12 x 4 m wall at z = -3 facing it, and a 1 x 2 m board 0.3 m in front of
// the one light (0, 1.5, 0) that shadows the whole middle of the wall (|x| < 5) from it while
// the floor in front is lit.
Mesh wallScene() {
    Mesh m;
    m.quad({-6, 0, -6}, {-6, 0, 6}, {6, 0, 6}, {6, 0, -6}, {0, 1, 0});
    m.quad({-6, 0, -3}, {6, 0, -3}, {6, 4, -3}, {-6, 4, -3}, {0, 0, 1});
    m.quad({-0.5f, 0.5f, -0.3f}, {0.5f, 0.5f, -0.3f}, {0.5f, 2.5f, -0.3f}, {-0.5f, 2.5f, -0.3f},
           {0, 0, 1});
    return m;
}

gpu::LightGpu wallLight() {
    gpu::LightGpu l{};
    l.position_range = glm::vec4(0.0f, 1.5f, 0.0f, 20.0f);
    l.color_intensity = glm::vec4(1.0f, 0.9f, 0.8f, 8.0f);
    l.direction_type = glm::vec4(0, -1, 0, float(LANTERN_LIGHT_POINT));
    l.cone = glm::vec4(-1, 1, 0, 0);
    return l;
}

render::Camera wallCamera() {
    render::Camera c;
    c.eye = {0.0f, 2.0f, 5.0f};
    c.target = {0.0f, 1.2f, -3.0f};
    c.yfov_degrees = 60.0f;
    return c;
}

std::unique_ptr<session::RenderSession> giSession(const std::filesystem::path& scene) {
    auto desc = test::sessionDesc(scene, 1, kW, kH);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.renderer.debug_restir_readback = true;
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    REQUIRE(s.value()->renderer().restirGiAvailable());
    return std::move(s.value());
}

struct Images {
    Texels di, gi;
};

// One frame, completed at once: the view's ReSTIR (direct) and GI images.
Images renderGi(render::Renderer& renderer, const render::Camera& camera,
                std::span<const gpu::LightGpu> lights) {
    auto views = test::requestsFor({camera}, kW, kH);
    views[0].readback = false;
    views[0].read_restir = true;
    views[0].read_restir_gi = true;
    Images out;
    const auto keep = [&](const render::CompletedFrame& f) {
        for (const auto& img : f.restir) out.di = img.texels;
        for (const auto& img : f.restir_gi) out.gi = img.texels;
    };
    render::FrameContent content;
    content.lights = lights;
    renderer.render(views, keep, content);
    renderer.flush(keep);
    REQUIRE(out.di.size() == size_t(kW) * kH);
    REQUIRE(out.gi.size() == size_t(kW) * kH);
    return out;
}

double lum(const glm::vec4& c) {
    return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

render::RenderToggles giToggles(bool temporal, uint32_t spatial, bool brute, bool sky) {
    render::RenderToggles t;
    t.restir_gi = true;
    t.restir_brute_force = brute;  // restir-di's image: every light, exact
    t.restir_gi_brute_force = brute;
    t.restir_gi_temporal = temporal;
    t.restir_gi_spatial_passes = spatial;
    t.restir_gi_sky = sky;
    return t;
}

// The brute-force GI image averaged over `frames` frames (32 rays a pixel each), and the
// brute-force direct image.
Images bruteForce(render::Renderer& r, const render::Camera& camera,
                  std::span<const gpu::LightGpu> lights, bool sky, uint32_t frames) {
    r.setToggles(giToggles(false, 0, true, sky));
    Images mean;
    for (uint32_t f = 0; f < frames; ++f) {
        Images one = renderGi(r, camera, lights);
        if (f == 0) {
            mean = one;
            for (glm::vec4& t : mean.gi) t /= float(frames);
            continue;
        }
        for (size_t i = 0; i < one.gi.size(); ++i) mean.gi[i] += one.gi[i] / float(frames);
    }
    return mean;
}

// A frame without restir-gi: no history.
void forget(render::Renderer& r, const render::Camera& camera) {
    r.setToggles(render::RenderToggles{});
    test::renderFrames(r, test::requestsFor({camera}, kW, kH), 1);
}

// Per-pixel relative MSE against `ref` over the pixels with indirect light, with the
// project's ε (image/HdrImage.h): a pixel darker than ~0.01 counts absolutely, so the
// reference's own noise on a pixel with almost no light (512 rays miss the rare bright
// path there) does not decide the figure.
double relMse(const Texels& img, const Texels& ref) {
    double sum = 0.0;
    size_t n = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
        const double r = lum(ref[i]);
        if (r <= 0.0) continue;
        const double d = lum(img[i]) - r;
        sum += d * d / (r * r + kRelMseEpsilon);
        ++n;
    }
    REQUIRE(n > ref.size() / 4);
    return sum / double(n);
}

}  // namespace

// The wall's pixels: no direct light at all (restir-di's exact image is 0 there), but light
// off the floor. Sky off (the hook), so that the bounce is all there is.
TEST_CASE("restir-gi: a wall in shadow gets the floor's bounce, as much as brute force says") {
    test::TempDir dir;
    auto s = giSession(writeScene(dir, wallScene(), true, "wall"));
    render::Renderer& r = s->renderer();
    const gpu::LightGpu lights[] = {wallLight()};
    const Images ref = bruteForce(r, wallCamera(), lights, false, 8);
    // Without reuse the estimator is unbiased: 32 frames' mean against brute force.
    forget(r, wallCamera());
    r.setToggles(giToggles(false, 0, false, false));
    Texels mean(ref.gi.size(), glm::vec4(0.0f));
    for (uint32_t f = 0; f < 24; ++f) {
        const Texels gi = renderGi(r, wallCamera(), lights).gi;
        for (size_t i = 0; i < gi.size(); ++i) mean[i] += gi[i] / 24.0f;
    }
    // With reuse (temporal + 1 spatial pass), frame 8.
    forget(r, wallCamera());
    r.setToggles(giToggles(true, 1, false, false));
    Images reuse;
    for (uint32_t f = 0; f < 8; ++f) reuse = renderGi(r, wallCamera(), lights);
    size_t wall = 0;
    double sum_ref = 0.0, sum_mean = 0.0, sum_reuse = 0.0, di_max = 0.0;
    for (size_t i = 0; i < ref.gi.size(); ++i) {
        // No direct light (the wall, the floor right behind the board), some indirect (not
        // the sky's pixels).
        if (lum(ref.di[i]) != 0.0 || lum(ref.gi[i]) <= 0.0) continue;
        ++wall;
        sum_ref += lum(ref.gi[i]);
        sum_mean += lum(mean[i]);
        sum_reuse += lum(reuse.gi[i]);
        di_max = std::max(di_max, lum(reuse.di[i]));
    }
    MESSAGE("restir-gi wall: " << wall << " unlit pixels, brute-force indirect mean "
                               << sum_ref / double(std::max<size_t>(wall, 1))
                               << "; no-reuse mean of 24 / brute " << sum_mean / sum_ref
                               << "; reuse frame 8 / brute " << sum_reuse / sum_ref
                               << "; restir-di there at most " << di_max);
    CHECK(wall > ref.gi.size() / 10);
    CHECK(sum_ref / double(wall) > 1e-3);
    // Unbiased without reuse (24 frames over ~3800 pixels: well within 4 %); the biased
    // spatial reuse within 8 % (measured 1.005 and 0.973 on lavapipe 25).
    CHECK(std::abs(sum_mean / sum_ref - 1.0) < 0.04);
    CHECK(std::abs(sum_reuse / sum_ref - 1.0) < 0.08);
    CHECK(di_max == 0.0);
    CHECK(s->device().validationMessageCount() == 0);
}

// Each frame alone against the brute-force estimate (16 frames of 32 rays: 512 a pixel).
TEST_CASE("restir-gi: a still camera's per-frame error falls as reservoirs accumulate") {
    test::TempDir dir;
    auto s = giSession(writeScene(dir, wallScene(), true, "wall"));
    render::Renderer& r = s->renderer();
    const gpu::LightGpu lights[] = {wallLight()};
    const Texels ref = bruteForce(r, wallCamera(), lights, false, 16).gi;
    forget(r, wallCamera());
    r.setToggles(giToggles(false, 0, false, false));
    const double alone = relMse(renderGi(r, wallCamera(), lights).gi, ref);
    forget(r, wallCamera());
    r.setToggles(giToggles(true, 1, false, false));
    std::vector<double> rel;
    for (uint32_t f = 0; f < 16; ++f)
        rel.push_back(relMse(renderGi(r, wallCamera(), lights).gi, ref));
    MESSAGE("restir-gi per-frame relMSE: no reuse " << alone << "; temporal + spatial: frame 1 "
                                                    << rel.front() << ", 4 " << rel[3] << ", 16 "
                                                    << rel.back());
    CHECK(rel.back() < 0.5 * rel.front());
    CHECK(rel.back() < alone / 4.0);
    CHECK(s->device().validationMessageCount() == 0);
}

// An open floor (no light but the sky; the sun only lights hits, and there are none): every
// ray misses, so the indirect light is the sky's irradiance / π, integrated here on the CPU
// from the sky RenderSession builds (the default sun: a day sky with a faint disk). A closed
// box seen from inside: no ray leaves it, no light is in it: exactly 0.
TEST_CASE("restir-gi: rays that miss bring the sky, a closed box has no indirect light") {
    test::TempDir dir;
    Mesh floor;
    floor.quad({-6, 0, -6}, {-6, 0, 6}, {6, 0, 6}, {6, 0, -6}, {0, 1, 0});
    render::Camera above;
    above.eye = {0.0f, 6.0f, 3.0f};
    above.target = {0.0f, 0.0f, 0.0f};
    double expect = 0.0;
    {
        auto s = giSession(writeScene(dir, floor, false, "floor"));
        SkyParams sky;  // RenderSession's day sky
        sky.sun_direction = render::lightingFor(s->scene()).sun_direction;
        sky.sun_intensity = 0.25f;
        // (1/π) ∫ L cos dω over the upper hemisphere, midpoint rule in (cos θ, φ): dω = dμ dφ.
        constexpr int kN = 256;
        glm::dvec3 e(0.0);
        for (int i = 0; i < kN; ++i)
            for (int j = 0; j < 2 * kN; ++j) {
                const double mu = (i + 0.5) / kN, phi = (j + 0.5) * kPi / kN;
                const double st = std::sqrt(1.0 - mu * mu);
                const glm::vec3 d(float(st * std::cos(phi)), float(mu), float(st * std::sin(phi)));
                e += glm::dvec3(skyRadiance(sky, d)) * mu * (1.0 / kN) * (kPi / kN);
            }
        e /= kPi;
        expect = 0.2126 * e.r + 0.7152 * e.g + 0.0722 * e.b;
        render::Renderer& r = s->renderer();
        r.setToggles(giToggles(true, 1, false, true));
        Texels gi;
        for (uint32_t f = 0; f < 8; ++f) gi = renderGi(r, above, {}).gi;
        forget(r, above);  // the reservoirs hold the sky's radiance
        r.setToggles(giToggles(true, 1, false, false));
        Texels dark;
        for (uint32_t f = 0; f < 2; ++f) dark = renderGi(r, above, {}).gi;
        double sum = 0.0, dark_max = 0.0;
        size_t n = 0;
        for (size_t i = 0; i < gi.size(); ++i) {
            if (lum(gi[i]) <= 0.0) continue;  // the sky's own pixels: nothing
            sum += lum(gi[i]);
            ++n;
            dark_max = std::max(dark_max, lum(dark[i]));
        }
        MESSAGE("restir-gi open floor: " << n << " pixels, indirect mean " << sum / double(n)
                                         << " vs the sky's irradiance / pi " << expect
                                         << "; sky off: at most " << dark_max);
        CHECK(n > gi.size() / 2);
        CHECK(expect > 0.01);
        // Measured 0.5 % apart: the environment map's texels against the analytic sky.
        CHECK(std::abs(sum / double(n) / expect - 1.0) < 0.05);
        CHECK(dark_max == 0.0);
        CHECK(s->device().validationMessageCount() == 0);
    }
    {
        Mesh closed;
        closed.box({-2, 0, -2}, {2, 4, 2});
        auto s = giSession(writeScene(dir, closed, false, "box"));
        render::Renderer& r = s->renderer();
        render::Camera inside;
        inside.eye = {0.0f, 2.0f, 1.5f};
        inside.target = {0.0f, 1.0f, -2.0f};
        inside.yfov_degrees = 70.0f;
        r.setToggles(giToggles(true, 1, false, true));
        Texels gi;
        for (uint32_t f = 0; f < 4; ++f) gi = renderGi(r, inside, {}).gi;
        double worst = 0.0;
        for (const glm::vec4& t : gi) worst = std::max(worst, lum(t));
        MESSAGE("restir-gi closed box: indirect at most " << worst);
        CHECK(worst == 0.0);
        CHECK(s->device().validationMessageCount() == 0);
    }
}

// Each reservoir region is one storage buffer that one descriptor sees whole. At 2560x1440 a
// GI region (64 B a pixel) is 225 MiB, and so is a restir-di history region (its 32 B
// reservoirs, then each pixel's fallback), past lavapipe's 128 MiB maxStorageBufferRange:
// neither tier is made (their descriptor writes were a validation error before), each says
// why, and the device's other tiers stay.
TEST_CASE(
    "restir-gi: views too large for the device's storage buffers refuse the tier, saying so") {
    test::TempDir dir;
    Mesh floor;
    floor.quad({-6, 0, -6}, {-6, 0, 6}, {6, 0, 6}, {6, 0, -6}, {0, 1, 0});
    auto desc = test::sessionDesc(writeScene(dir, floor, false, "floor"), 1, 2560, 1440);
    desc.device.ray_tracing = vk::RayTracing::On;
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    const uint64_t limit = (*s)->device().info().max_storage_buffer_range;
    MESSAGE("maxStorageBufferRange " << limit);
    const uint64_t region = uint64_t(2560) * 1440 * sizeof(gpu::GiReservoirGpu);
    static_assert(sizeof(gpu::GiReservoirGpu) == 2 * sizeof(gpu::ReservoirGpu));
    if (region <= limit) {
        // A device with larger buffers (not lavapipe): nothing to refuse.
        MESSAGE("SKIPPED the refusal: this device's storage buffers hold a 1440p GI region");
        CHECK((*s)->renderer().restirGiAvailable());
        return;
    }
    const render::Renderer& r = (*s)->renderer();
    CHECK_FALSE(r.restirAvailable());
    CHECK_FALSE(r.restirGiAvailable());
    const std::string di = session::checkForcedTier(**s, tier::Tier::RestirDi);
    const std::string gi = session::checkForcedTier(**s, tier::Tier::RestirGi);
    MESSAGE(di);
    MESSAGE(gi);
    CHECK(di.find("--tier restir-di: views up to 2560x1440 need 225.0 MiB") == 0);
    CHECK(di.find("more than this device's maxStorageBufferRange") != std::string::npos);
    CHECK(gi.find("--tier restir-gi: restir-gi needs restir-di: views up to 2560x1440 need "
                  "225.0 MiB") == 0);
    CHECK(session::checkForcedTier(**s, tier::Tier::RtShadows).empty());
    CHECK(session::checkForcedTier(**s, tier::Tier::Raster).empty());
    CHECK((*s)->device().validationMessageCount() == 0);
}
