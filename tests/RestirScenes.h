// The restir tests' shared scene and helpers: a floor with a floating cube, point lights in
// a few and a many-light arrangement, a session with ReSTIR image readback, one frame's ReSTIR
// images, and the per-pixel relMSE of those linear images. Test-only; render thread.
#pragma once

#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "GltfTestAssets.h"
#include "GpuTestUtil.h"
#include "OccluderScene.h"
#include "render/RestirPass.h"

namespace lantern::test::restir {

constexpr uint32_t kW = 160, kH = 90;

// A 12 m ground plane and a 2 m cube floating 1 m above it (tests/RtShadowsTest.cpp's
// occluder scene), dielectric (metallic 0) so lights show as diffuse pools.
inline std::filesystem::path writeFloorScene(const TempDir& dir) {
    AssetBuilder a;
    addGround(a);
    addCube(a, {0.0f, 2.0f, 0.0f}, 1.0f);
    a.gltf["materials"] = nlohmann::json::array(
        {{{"doubleSided", true},
          {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}}});
    a.gltf["meshes"][0]["primitives"][0]["material"] = 0;
    a.gltf["meshes"][1]["primitives"][0]["material"] = 0;
    return a.writeGltf(dir.path(), "floor");
}

// The floor under a grating: 8 x 8 cubes of 16 cm, 40 cm apart, 1.2 m up, so a light above
// casts a fine checker of shadows a few pixels wide — most lit floor pixels then have
// shadowed pixels within the spatial radius, where the biased merge darkens.
inline std::filesystem::path writeGratingScene(const TempDir& dir) {
    AssetBuilder a;
    addGround(a);
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j)
            addCube(a, {-1.4f + 0.4f * float(i), 1.2f, -1.4f + 0.4f * float(j)}, 0.08f);
    a.gltf["materials"] = nlohmann::json::array(
        {{{"doubleSided", true},
          {"pbrMetallicRoughness", {{"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}}});
    for (auto& mesh : a.gltf["meshes"]) mesh["primitives"][0]["material"] = 0;
    return a.writeGltf(dir.path(), "grating");
}

inline gpu::LightGpu pointLight(glm::vec3 p, glm::vec3 colour, float intensity, float range) {
    gpu::LightGpu l{};
    l.position_range = glm::vec4(p, range);
    l.color_intensity = glm::vec4(colour, intensity);
    l.direction_type = glm::vec4(0, -1, 0, float(LANTERN_LIGHT_POINT));
    l.cone = glm::vec4(-1, 1, 0, 0);
    return l;
}

// Three lights of unequal power around the cube, low enough that it shadows each.
inline std::vector<gpu::LightGpu> fewLights() {
    return {pointLight({-3.0f, 1.5f, 0.0f}, {1.0f, 0.8f, 0.6f}, 6.0f, 9.0f),
            pointLight({3.0f, 1.2f, 1.0f}, {0.5f, 0.7f, 1.0f}, 3.0f, 9.0f),
            pointLight({0.0f, 1.0f, -3.5f}, {1.0f, 1.0f, 1.0f}, 1.5f, 9.0f)};
}

// 64 lights on an 8x8 grid 0.5 m over the floor, colours and powers spread by a fixed seed.
inline std::vector<gpu::LightGpu> manyLights() {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<gpu::LightGpu> out;
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            const glm::vec3 p{-5.25f + 1.5f * float(i), 0.5f + u(rng), -5.25f + 1.5f * float(j)};
            const glm::vec3 c{0.3f + 0.7f * u(rng), 0.3f + 0.7f * u(rng), 0.3f + 0.7f * u(rng)};
            out.push_back(pointLight(p, c, 0.2f + 2.0f * u(rng), 4.0f));
        }
    return out;
}

inline render::Camera floorCamera() {
    render::Camera c;
    c.eye = {-7.0f, 9.0f, -8.0f};
    c.target = {0.0f, 0.5f, 0.0f};
    return c;
}

// Looking down on the grating's shadows from the side of the second light.
inline render::Camera gratingCamera() {
    render::Camera c;
    c.eye = {0.0f, 6.0f, -4.0f};
    c.target = {0.0f, 0.0f, 0.0f};
    return c;
}

// A bright light over the grating and a dimmer one off to the side (their shadows cross).
inline std::vector<gpu::LightGpu> gratingLights() {
    return {pointLight({0.1f, 3.5f, 0.05f}, {1.0f, 0.9f, 0.8f}, 8.0f, 12.0f),
            pointLight({-2.5f, 2.5f, 1.5f}, {0.6f, 0.8f, 1.0f}, 3.0f, 12.0f)};
}

inline std::unique_ptr<session::RenderSession> restirSession(const std::filesystem::path& scene,
                                                             uint32_t views) {
    auto desc = sessionDesc(scene, views, kW, kH);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.renderer.debug_restir_readback = true;
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    REQUIRE(s.value()->renderer().restirAvailable());
    return std::move(s.value());
}

using Texels = std::vector<glm::vec4>;

// One frame of `views`, completed at once: each view's ReSTIR image by view index.
inline std::vector<Texels> renderRestir(render::Renderer& renderer,
                                        std::vector<render::ViewRequest> views,
                                        std::span<const gpu::LightGpu> lights) {
    for (auto& v : views) {
        v.readback = false;
        v.read_restir = true;
    }
    std::vector<Texels> out(views.size());
    const auto keep = [&](const render::CompletedFrame& f) {
        for (const auto& img : f.restir) out[img.view] = img.texels;
    };
    render::FrameContent content;
    content.lights = lights;
    renderer.render(views, keep, content);
    renderer.flush(keep);
    for (const Texels& t : out) REQUIRE(t.size() == size_t(kW) * kH);
    return out;
}

inline double lum(const glm::vec4& c) {
    return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
}

// Per-pixel relative MSE against `ref` over the pixels the reference lights.
inline double relMse(const Texels& img, const Texels& ref) {
    double sum = 0.0;
    size_t n = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
        const double r = lum(ref[i]);
        if (r <= 1e-4) continue;
        const double d = lum(img[i]) - r;
        sum += d * d / (r * r);
        ++n;
    }
    REQUIRE(n > ref.size() / 4);
    return sum / double(n);
}

// Shadow edges of `ref`: lit pixels with a pixel within 2 px that gets under 60 % of their
// light — where a neighbour's sample may be blocked here (the biased merge's darkening).
inline std::vector<bool> shadowEdges(const Texels& ref) {
    std::vector<bool> edge(ref.size(), false);
    for (int y = 2; y + 2 < int(kH); ++y)
        for (int x = 2; x + 2 < int(kW); ++x) {
            const double c = lum(ref[size_t(y) * kW + size_t(x)]);
            if (c <= 1e-4) continue;
            for (int dy = -2; dy <= 2; ++dy)
                for (int dx = -2; dx <= 2; ++dx)
                    if (lum(ref[size_t(y + dy) * kW + size_t(x + dx)]) < 0.6 * c)
                        edge[size_t(y) * kW + size_t(x)] = true;
        }
    return edge;
}

// The light of `img` over `ref`'s, summed over the pixels where `mask` is true (all: empty).
inline double lightRatio(const Texels& img, const Texels& ref, const std::vector<bool>& mask) {
    double sum_img = 0.0, sum_ref = 0.0;
    for (size_t i = 0; i < ref.size(); ++i) {
        if (!mask.empty() && !mask[i]) continue;
        sum_img += lum(img[i]);
        sum_ref += lum(ref[i]);
    }
    REQUIRE(sum_ref > 0.0);
    return sum_img / sum_ref;
}

// The mean ReSTIR image of `frames` frames of one view.
inline Texels meanRestir(render::Renderer& r, const std::vector<render::ViewRequest>& views,
                         std::span<const gpu::LightGpu> lights, uint32_t frames) {
    Texels mean(size_t(kW) * kH, glm::vec4(0.0f));
    for (uint32_t f = 0; f < frames; ++f) {
        const Texels img = renderRestir(r, views, lights).at(0);
        for (size_t i = 0; i < img.size(); ++i) mean[i] += img[i] / float(frames);
    }
    return mean;
}

inline render::RenderToggles restirToggles(bool temporal, uint32_t spatial, bool brute_force) {
    render::RenderToggles t;
    t.restir_di = true;
    t.restir_temporal = temporal;
    t.restir_spatial_passes = spatial;
    t.restir_brute_force = brute_force;
    return t;
}

}  // namespace lantern::test::restir
