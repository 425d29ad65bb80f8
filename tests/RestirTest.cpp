// restir-di (RenderToggles::restir_di, RestirPass) on the real device (lavapipe 25 has ray
// queries): the alias table's frequencies match its weights; on a floor with an occluder and
// a few point lights the mean of ReSTIR frames without reuse converges to the brute-force
// sum (every light, one shadow ray each); with a still camera over many lights each frame's
// error against that sum falls as reservoirs accumulate; two views that swap places keep their
// own reservoirs. Images are the ReSTIR image itself (linear RGBA16F, read back), so nothing
// of the sun, sky or tonemap enters. 160x90, at most 32 frames; validation on.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include <nlohmann/json.hpp>

#include "GltfTestAssets.h"
#include "GpuTestUtil.h"
#include "RestirScenes.h"
#include "render/AliasTable.h"
#include "render/RestirPass.h"

using namespace lantern;

using namespace lantern::test::restir;

TEST_CASE("restir alias table: draw frequencies match the weights (Vose)") {
    const std::vector<float> weights = {5.0f, 0.0f, 1.0f, 12.0f, 0.5f, 3.0f, 0.0f, 7.5f};
    std::vector<gpu::AliasEntryGpu> table;
    const float total = render::buildAliasTable(weights, table);
    REQUIRE(table.size() == weights.size());
    CHECK(total == doctest::Approx(29.0));
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<uint32_t> counts(weights.size(), 0);
    constexpr uint32_t kDraws = 400000;
    for (uint32_t i = 0; i < kDraws; ++i) ++counts[render::sampleAliasTable(table, u(rng), u(rng))];
    for (size_t i = 0; i < weights.size(); ++i) {
        const double expect = weights[i] / total;
        CHECK(table[i].pdf == doctest::Approx(expect));
        // 400k draws: a frequency's standard error is below 0.0008.
        CHECK(std::abs(double(counts[i]) / kDraws - expect) < 0.004);
        if (weights[i] == 0.0f) CHECK(counts[i] == 0);
    }
    // No weight at all: every pdf 0 (the shader then draws nothing).
    const std::vector<float> none = {0.0f, 0.0f};
    CHECK(render::buildAliasTable(none, table) == 0.0f);
    CHECK(table[0].pdf == 0.0f);
    // Power: luminance of the colour times intensity.
    const gpu::LightGpu white{{0, 0, 0, 1}, {1, 1, 1, 2}, {}, {}};
    CHECK(render::lightPower(white) == doctest::Approx(2.0));
}

TEST_CASE("restir history slots: by id, kept for a while, reused, none twice a frame") {
    render::RestirHistorySlots slots(2);
    slots.beginFrame(0, 60);
    auto a = slots.acquire(10, 160, 90);
    auto b = slots.acquire(20, 80, 45);
    CHECK(a.slot >= 0);
    CHECK(b.slot >= 0);
    CHECK(a.slot != b.slot);
    CHECK_FALSE(a.history);
    CHECK(slots.acquire(10, 160, 90).slot == -1);  // twice in a frame
    CHECK(slots.acquire(render::kNoViewId, 160, 90).slot == -1);
    slots.beginFrame(1, 60);
    const auto b1 = slots.acquire(20, 160, 90);  // order swapped, size changed
    const auto a1 = slots.acquire(10, 160, 90);
    CHECK(b1.slot == b.slot);
    CHECK(a1.slot == a.slot);
    CHECK(b1.history);
    CHECK(b1.width == 80);     // the size its reservoirs were made at
    slots.beginFrame(70, 60);  // both gone stale
    CHECK(slots.used() == 0);
    CHECK_FALSE(slots.acquire(10, 160, 90).history);
}

TEST_CASE("restir-di: without reuse the mean of frames converges to the brute-force sum") {
    test::TempDir dir;
    auto s = restirSession(writeFloorScene(dir), 1);
    render::Renderer& r = s->renderer();
    const auto lights = fewLights();
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    r.setToggles(restirToggles(false, 0, true));
    const Texels ref = renderRestir(r, views, lights).at(0);
    r.setToggles(restirToggles(false, 0, false));
    constexpr uint32_t kFrames = 32;
    Texels mean(ref.size(), glm::vec4(0.0f));
    double first_rel = 0.0;
    for (uint32_t f = 0; f < kFrames; ++f) {
        const Texels img = renderRestir(r, views, lights).at(0);
        if (f == 0) first_rel = relMse(img, ref);
        for (size_t i = 0; i < img.size(); ++i) mean[i] += img[i] / float(kFrames);
    }
    // The whole image's light (bias shows here; noise averages out over 14 400 pixels), and
    // the pixels the occluder shadows from every light stay dark.
    double sum_mean = 0.0, sum_ref = 0.0, dark_mean = 0.0;
    size_t dark = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
        sum_mean += lum(mean[i]);
        sum_ref += lum(ref[i]);
        if (lum(ref[i]) == 0.0 && mean[i].a > 0.0) {
            ++dark;
            dark_mean += lum(mean[i]);
        }
    }
    const double rel_mean = relMse(mean, ref);
    MESSAGE("restir-di no reuse (3 lights): image light mean/ref = "
            << sum_mean / sum_ref << ", relMSE 1 frame " << first_rel << ", mean of 32 " << rel_mean
            << ", dark pixels " << dark << " light there " << dark_mean);
    CHECK(sum_ref > 0.0);
    CHECK(sum_mean / sum_ref == doctest::Approx(1.0).epsilon(0.02));
    // Averaging 32 independent frames divides the per-pixel error by about 32.
    CHECK(rel_mean < first_rel / 8.0);
    CHECK(rel_mean < 0.01);
    CHECK(dark_mean == 0.0);
    CHECK(s->device().validationMessageCount() == 0);
}

// Each frame alone against the brute-force sum. Temporal reuse alone: the error falls as M
// grows (16 frames: well under half of the first's). Temporal + 2 spatial passes: far below
// RIS alone from the first frame, and it does not rise as frames go on (the history keeps the
// temporal reservoirs: spatial output fed back made the biased merge compound, 0.042 at frame
// 4 → 0.072 at 16), ending at or below temporal alone.
TEST_CASE("restir-di: a still camera's per-frame error falls as reservoirs accumulate") {
    test::TempDir dir;
    auto s = restirSession(writeFloorScene(dir), 1);
    render::Renderer& r = s->renderer();
    const auto lights = manyLights();
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    r.setToggles(restirToggles(false, 0, true));
    const Texels ref = renderRestir(r, views, lights).at(0);
    r.setToggles(restirToggles(false, 0, false));
    const double ris = relMse(renderRestir(r, views, lights).at(0), ref);
    const auto run = [&](uint32_t spatial) {
        r.setToggles(render::RenderToggles{});  // a frame without restir-di: no history
        test::renderFrames(r, views, 1);
        r.setToggles(restirToggles(true, spatial, false));
        std::vector<double> rel;
        for (uint32_t f = 0; f < 16; ++f)
            rel.push_back(relMse(renderRestir(r, views, lights).at(0), ref));
        return rel;
    };
    const std::vector<double> temporal = run(0);
    const std::vector<double> full = run(2);
    MESSAGE("restir-di 64 lights, per-frame relMSE: RIS only "
            << ris << "; temporal only: frame 1 " << temporal.front() << ", 4 " << temporal[3]
            << ", 16 " << temporal.back() << "; temporal + spatial x2: frame 1 " << full.front()
            << ", 4 " << full[3] << ", 16 " << full.back());
    CHECK(temporal.back() < 0.5 * temporal.front());
    CHECK(temporal.back() < ris / 4.0);
    CHECK(full.front() < ris / 4.0);
    CHECK(full.back() < ris / 4.0);
    CHECK(full.back() <= full[3] * 1.05);  // no rise from frame 4 to 16 (5 %: noise)
    CHECK(full.back() <= temporal.back());
    CHECK(s->device().validationMessageCount() == 0);
}

// Lights a few cm over the floor (the arena's lanterns beside their housing): p̂ ∝ 1/d² changes
// several-fold from one pixel to the next, where the plain 1/M spatial merge gave a neighbour's
// sample its M's share of the pixel however much brighter it is here, and both spatial passes
// raised the per-frame error over temporal reuse alone (the arena: 0.0028 against 0.0007).
// With the balance-heuristic weights the spatial passes lower it.
TEST_CASE("restir-di: spatial reuse lowers the error where the target changes fast per pixel") {
    test::TempDir dir;
    auto s = restirSession(writeFloorScene(dir), 1);
    render::Renderer& r = s->renderer();
    std::vector<gpu::LightGpu> lights = manyLights();
    for (size_t i = 0; i < lights.size(); ++i) {
        lights[i].position_range.y = 0.04f + 0.02f * float(i % 4);
        lights[i].position_range.w = 1.5f;
        lights[i].color_intensity.w *= 0.05f;
    }
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    r.setToggles(restirToggles(false, 0, true));
    const Texels ref = renderRestir(r, views, lights).at(0);
    const auto lastFrames = [&](uint32_t spatial) {
        r.setToggles(render::RenderToggles{});  // a frame without restir-di: no history
        test::renderFrames(r, views, 1);
        r.setToggles(restirToggles(true, spatial, false));
        double sum = 0.0;
        for (uint32_t f = 0; f < 16; ++f) {
            const double e = relMse(renderRestir(r, views, lights).at(0), ref);
            if (f >= 12) sum += e / 4.0;
        }
        return sum;
    };
    const double temporal = lastFrames(0);
    const double full = lastFrames(2);
    MESSAGE("lights 4-10 cm over the floor, per-frame relMSE (frames 13-16): temporal only "
            << temporal << ", temporal + spatial x2 " << full);
    CHECK(full < 0.8 * temporal);
    CHECK(s->device().validationMessageCount() == 0);
}

// Spatial reuse alone (no temporal, so frames are independent), the mean of 32 frames against
// the brute-force sum on the occluder scene: the unbiased mode (visibility-aware weights) gets the
// whole image's light and the shadow edges' right, the biased 1/M merge is within a stated
// bound (it darkens where a neighbour's sample is blocked here).
TEST_CASE("restir-di: unbiased spatial reuse converges to the brute-force sum, biased near it") {
    test::TempDir dir;
    auto s = restirSession(writeFloorScene(dir), 1);
    render::Renderer& r = s->renderer();
    const auto lights = fewLights();
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    r.setToggles(restirToggles(false, 0, true));
    const Texels ref = renderRestir(r, views, lights).at(0);
    const std::vector<bool> edge = shadowEdges(ref);
    const size_t edges = size_t(std::count(edge.begin(), edge.end(), true));
    REQUIRE(edges > 100);
    const auto meanOf = [&](bool unbiased) {
        render::RenderToggles t = restirToggles(false, 2, false);
        t.restir_unbiased = unbiased;
        r.setToggles(t);
        const Texels mean = meanRestir(r, views, lights, 32);
        return std::array<double, 3>{lightRatio(mean, ref, {}), relMse(mean, ref),
                                     lightRatio(mean, ref, edge)};
    };
    const auto unbiased = meanOf(true);
    const auto biased = meanOf(false);
    MESSAGE(
        "restir-di spatial x2, no temporal, mean of 32 frames: image light mean/ref, relMSE "
        "of the mean, light at "
        << edges << " shadow-edge pixels mean/ref: unbiased " << unbiased[0] << ", " << unbiased[1]
        << ", " << unbiased[2] << "; biased " << biased[0] << ", " << biased[1] << ", "
        << biased[2]);
    CHECK(unbiased[0] == doctest::Approx(1.0).epsilon(0.01));
    CHECK(unbiased[2] == doctest::Approx(1.0).epsilon(0.02));
    // The biased merge's stated bounds: the image's light within 2 %, the edges' within 10 %.
    CHECK(biased[0] == doctest::Approx(1.0).epsilon(0.02));
    CHECK(biased[2] == doctest::Approx(1.0).epsilon(0.10));
    CHECK(s->device().validationMessageCount() == 0);
}

// A grating's shadows a few pixels wide, so most lit pixels have shadowed neighbours. The
// three-ray design's biased merge darkened there (a neighbour's blocked sample had W = 0 but
// counted its M); the unbiased Z counts only neighbours that see the kept sample. With one
// ray a pixel (the biased default) no candidate is zeroed before the merge, so the biased mode
// no longer darkens either. Spatial reuse alone (frames independent), the mean of 32 frames
// against the brute-force sum: both within 3 % at the shadow edges.
TEST_CASE("restir-di: at a grating's fine shadows both modes converge, one ray a pixel") {
    test::TempDir dir;
    auto s = restirSession(writeGratingScene(dir), 1);
    render::Renderer& r = s->renderer();
    const auto lights = gratingLights();
    const auto views = test::requestsFor({gratingCamera()}, kW, kH);
    r.setToggles(restirToggles(false, 0, true));
    const Texels ref = renderRestir(r, views, lights).at(0);
    const std::vector<bool> edge = shadowEdges(ref);
    const size_t edges = size_t(std::count(edge.begin(), edge.end(), true));
    REQUIRE(edges > 1000);
    struct Figures {
        double image, edges, relmse;
    };
    const auto meanOf = [&](bool unbiased) {
        render::RenderToggles t = restirToggles(false, 2, false);
        t.restir_unbiased = unbiased;
        r.setToggles(t);
        const Texels mean = meanRestir(r, views, lights, 32);
        return Figures{lightRatio(mean, ref, {}), lightRatio(mean, ref, edge), relMse(mean, ref)};
    };
    const Figures unbiased = meanOf(true);
    const Figures biased = meanOf(false);
    MESSAGE("grating, spatial x2, mean of 32 frames, mean/ref light over the image and at "
            << edges << " shadow-edge pixels, relMSE of the mean: unbiased " << unbiased.image
            << ", " << unbiased.edges << ", " << unbiased.relmse << "; biased " << biased.image
            << ", " << biased.edges << ", " << biased.relmse);
    CHECK(unbiased.edges == doctest::Approx(1.0).epsilon(0.03));
    CHECK(unbiased.image == doctest::Approx(1.0).epsilon(0.02));
    CHECK(biased.edges == doctest::Approx(1.0).epsilon(0.03));
    CHECK(biased.image == doctest::Approx(1.0).epsilon(0.02));
    CHECK(s->device().validationMessageCount() == 0);
}

TEST_CASE("restir-di: two views that swap places keep their own reservoirs") {
    test::TempDir dir;
    const auto scene = writeFloorScene(dir);
    const auto lights = manyLights();
    render::Camera other = floorCamera();
    other.eye = {6.0f, 7.0f, -7.0f};
    const auto ab = test::requestsFor({floorCamera(), other}, kW, kH);  // ids 0, 1
    const std::vector<render::ViewRequest> ba = {ab[1], ab[0]};
    std::vector<Texels> straight, swapped;
    {
        auto s = restirSession(scene, 2);
        s->renderer().setToggles(restirToggles(true, 2, false));
        for (uint32_t f = 0; f < 8; ++f) straight = renderRestir(s->renderer(), ab, lights);
    }
    {
        auto s = restirSession(scene, 2);
        s->renderer().setToggles(restirToggles(true, 2, false));
        for (uint32_t f = 0; f < 8; ++f) {
            swapped = renderRestir(s->renderer(), f < 4 ? ab : ba, lights);
            if (f >= 4) std::swap(swapped[0], swapped[1]);  // back to id order
        }
        CHECK(s->device().validationMessageCount() == 0);
    }
    for (size_t v = 0; v < 2; ++v) {
        double diff = 0.0, total = 0.0;
        for (size_t i = 0; i < straight[v].size(); ++i) {
            diff += std::abs(lum(straight[v][i]) - lum(swapped[v][i]));
            total += lum(straight[v][i]);
        }
        MESSAGE("view id " << v << ": swapped vs straight, relative L1 " << diff / total);
        CHECK(total > 0.0);
        CHECK(diff / total < 0.01);
    }
}

// The tier's whole image: where every light gets a ray in both (three lights: rt-shadows
// traces the first three of each cluster), restir-di's brute-force image equals rt-shadows'
// — same BRDF, attenuation, shadow rays and sun — and ReSTIR's own (reuse on) is near it.
TEST_CASE("restir-di: its lit image matches rt-shadows' where both trace every light") {
    test::TempDir dir;
    auto s = restirSession(writeFloorScene(dir), 1);
    render::Renderer& r = s->renderer();
    const auto lights = fewLights();
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    render::FrameContent content;
    content.lights = lights;
    const auto frames = [&](const render::RenderToggles& t, uint32_t n) {
        r.setToggles(t);
        std::vector<Image8> images(1);
        const auto keep = [&](const render::CompletedFrame& f) {
            for (const auto& v : f.images)
                images[0].rgba.assign(v.rgba, v.rgba + size_t(v.width) * v.height * 4);
        };
        for (uint32_t i = 0; i < n; ++i) r.render(views, keep, content);
        r.flush(keep);
        return images[0];
    };
    render::RenderToggles rt;
    rt.rt_shadows = true;
    const Image8 rt_image = frames(rt, 1);
    const Image8 brute = frames(restirToggles(false, 0, true), 1);
    const Image8 restir = frames(restirToggles(true, 2, false), 8);
    REQUIRE(rt_image.rgba.size() == brute.rgba.size());
    int worst = 0;
    double sum_rt = 0.0, sum_restir = 0.0;
    for (size_t i = 0; i < rt_image.rgba.size(); ++i) {
        if (i % 4 == 3) continue;
        worst = std::max(worst, std::abs(int(rt_image.rgba[i]) - int(brute.rgba[i])));
        sum_rt += rt_image.rgba[i];
        sum_restir += restir.rgba[i];
    }
    MESSAGE("rt-shadows vs restir-di brute force: worst channel difference "
            << worst << "/255; ReSTIR (8 frames) / rt-shadows mean " << sum_restir / sum_rt);
    CHECK(worst <= 2);
    CHECK(sum_restir / sum_rt == doctest::Approx(1.0).epsilon(0.03));
    CHECK(r.restirFramesRecorded() >= 9);
    CHECK(s->device().validationMessageCount() == 0);
}

// Equal rays (the bench's relmse_ratio compares RIS alone and ReSTIR at equal rays per
// pixel): the tier traces one shadow ray a lit pixel, the shaded sample's (final visibility:
// its result written back into the history), as RIS alone does; the earlier design traced the
// kept candidate, the temporal winner and a reused sample too.
TEST_CASE("restir-di: the reuse traces no more shadow rays than RIS alone") {
    test::TempDir dir;
    auto s = restirSession(writeFloorScene(dir), 1);
    render::Renderer& r = s->renderer();
    const auto lights = manyLights();
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    const auto raysOf = [&](render::RenderToggles t) {
        r.setToggles(render::RenderToggles{});  // a frame without restir-di: no history
        test::renderFrames(r, views, 1);
        t.restir_count_rays = true;
        r.setToggles(t);
        renderRestir(r, views, lights);  // the history's first frame, not counted
        r.resetRestirRays();
        for (int f = 0; f < 4; ++f) renderRestir(r, views, lights);
        return double(r.restirRaysTraced()) / (4.0 * kW * kH);
    };
    const double ris = raysOf(restirToggles(false, 0, false));
    const double reuse = raysOf(restirToggles(true, 2, false));
    render::RenderToggles three = restirToggles(true, 2, false);
    three.restir_final_visibility = false;
    const double three_rays = raysOf(three);
    MESSAGE("shadow rays per pixel: RIS alone " << ris << ", temporal + spatial x2 " << reuse
                                                << ", the three-ray design " << three_rays);
    // At most one a pixel each; the reuse on a few more pixels (RIS alone traces none where
    // its kept candidate has no light).
    CHECK(ris > 0.3);
    CHECK(reuse <= 1.0);
    CHECK(reuse <= ris * 1.05);
    CHECK(reuse > 0.9 * ris);
    CHECK(three_rays > 1.2 * ris);
    CHECK(s->device().validationMessageCount() == 0);
}
