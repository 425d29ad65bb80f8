// restir-di under motion (issue 11: "temporal reuse does not smear under a moving camera or a
// moving light"). Each frame's ReSTIR image alone is compared with the brute-force sum (every
// light, one shadow ray each) at that frame's camera and lights, drawn by a second session
// so that its frames do not enter the first one's history. A light that jumps is lit where it
// is now and shadowed where the cube now hides it (samples are light ids, re-evaluated and
// re-traced on reuse); a camera that orbits keeps reuse's error below RIS alone's on every
// frame (reprojection by the motion target; disoccluded pixels start over). 160x90; validation.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "RestirScenes.h"

using namespace lantern;
using namespace lantern::test::restir;

namespace {

// The floor camera turned by `degrees` about the vertical axis through the cube.
render::Camera orbitCamera(float degrees) {
    render::Camera c = floorCamera();
    const float a = glm::radians(degrees);
    const glm::vec3 e = c.eye - c.target;
    c.eye = c.target + glm::vec3(e.x * std::cos(a) - e.z * std::sin(a), e.y,
                                 e.x * std::sin(a) + e.z * std::cos(a));
    return c;
}

double lightIn(const Texels& img, const std::vector<bool>& mask) {
    double sum = 0.0;
    for (size_t i = 0; i < img.size(); ++i)
        if (mask[i]) sum += lum(img[i]);
    return sum;
}

}  // namespace

TEST_CASE("restir-di: a light that jumps is lit where it is now, not where it was") {
    test::TempDir dir;
    const auto scene = writeFloorScene(dir);
    auto s = restirSession(scene, 1);
    auto brute = restirSession(scene, 1);
    brute->renderer().setToggles(restirToggles(false, 0, true));
    s->renderer().setToggles(restirToggles(true, 2, false));
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    // The brightest light (west of the cube) jumps east of it after 16 still frames.
    std::vector<gpu::LightGpu> before = fewLights(), after = before;
    after[0].position_range = glm::vec4(3.0f, 1.5f, -1.0f, after[0].position_range.w);
    Texels last_before;
    for (uint32_t f = 0; f < 16; ++f) last_before = renderRestir(s->renderer(), views, before)[0];
    const Texels ref_before = renderRestir(brute->renderer(), views, before)[0];
    const Texels now = renderRestir(s->renderer(), views, after)[0];
    const Texels ref_after = renderRestir(brute->renderer(), views, after)[0];
    // Pixels the moved light lit before and every light leaves dark now (the cube's new
    // shadow, west of it): a stale sample or a reused visibility would light them.
    std::vector<bool> hidden(ref_after.size()), lit(ref_after.size());
    size_t hidden_count = 0;
    for (size_t i = 0; i < ref_after.size(); ++i) {
        hidden[i] = ref_after[i].a > 0.0f && lum(ref_after[i]) == 0.0 && lum(ref_before[i]) > 0.01;
        lit[i] = lum(ref_after[i]) > 0.0;
        hidden_count += hidden[i] ? 1 : 0;
    }
    const double leak = lightIn(now, hidden) / std::max<size_t>(hidden_count, 1);
    const double lit_mean =
        lightIn(ref_after, lit) / double(std::count(lit.begin(), lit.end(), true));
    const double rel_before = relMse(last_before, ref_before), rel_after = relMse(now, ref_after);
    MESSAGE("light jump: " << hidden_count << " pixels newly shadowed, their mean light " << leak
                           << " (lit pixels' mean " << lit_mean << "); relMSE still " << rel_before
                           << ", first frame after the jump " << rel_after);
    REQUIRE(hidden_count > 100);
    CHECK(leak < 0.02 * lit_mean);
    // The first frame after the jump is as good as a start from scratch (RIS with spatial
    // reuse: ~0.015 here), not the old picture lagging ~20 frames behind (1.7 before
    // render::lightsContinue dropped the history).
    CHECK(rel_after < 0.05);
    CHECK(s->device().validationMessageCount() == 0);
}

TEST_CASE("restir lightsContinue: ids, jumps and power steps break the history") {
    const std::vector<gpu::LightGpu> a = fewLights();
    CHECK(render::lightsContinue(a, a));
    auto b = a;
    b[1].position_range += glm::vec4(0.5f, 0.0f, 0.0f, 0.0f);  // 0.5 m of a 9 m range: moving
    CHECK(render::lightsContinue(a, b));
    b[1].position_range += glm::vec4(2.0f, 0.0f, 0.0f, 0.0f);  // 2.5 m in one frame: a jump
    CHECK_FALSE(render::lightsContinue(a, b));
    b = a;
    b[2].color_intensity.w *= 1.5f;
    CHECK(render::lightsContinue(a, b));
    b[2].color_intensity.w *= 2.0f;
    CHECK_FALSE(render::lightsContinue(a, b));
    b = a;
    b.pop_back();  // ids after a removed light would name others
    CHECK_FALSE(render::lightsContinue(a, b));
}

// A light moving at 8 cm a frame (a carried lantern at 5 m/s and 60 fps) beside the cube, so
// its shadow sweeps the floor: each frame's reuse error stays below RIS alone's.
TEST_CASE("restir-di: a moving light's shadow is followed, reuse below RIS alone every frame") {
    test::TempDir dir;
    const auto scene = writeFloorScene(dir);
    auto s = restirSession(scene, 1);
    auto other = restirSession(scene, 1);
    s->renderer().setToggles(restirToggles(true, 2, false));
    const auto views = test::requestsFor({floorCamera()}, kW, kH);
    std::vector<double> reuse, ris;
    for (uint32_t f = 0; f < 32; ++f) {
        std::vector<gpu::LightGpu> lights = fewLights();
        const float z = f < 8 ? -2.0f : -2.0f + 0.08f * float(f - 8);
        lights[0].position_range = glm::vec4(-2.5f, 1.5f, z, 9.0f);
        const Texels img = renderRestir(s->renderer(), views, lights)[0];
        other->renderer().setToggles(restirToggles(false, 0, true));
        const Texels ref = renderRestir(other->renderer(), views, lights)[0];
        other->renderer().setToggles(restirToggles(false, 0, false));
        ris.push_back(relMse(renderRestir(other->renderer(), views, lights)[0], ref));
        reuse.push_back(relMse(img, ref));
    }
    double worst = 0.0, sum_reuse = 0.0, sum_ris = 0.0;
    for (uint32_t f = 8; f < 32; ++f) {
        worst = std::max(worst, reuse[f] / ris[f]);
        sum_reuse += reuse[f];
        sum_ris += ris[f];
    }
    MESSAGE("moving light, frames 9-32 mean relMSE: reuse " << sum_reuse / 24 << ", RIS alone "
                                                            << sum_ris / 24 << "; worst frame "
                                                            << "reuse/RIS " << worst);
    CHECK(worst < 0.5);
    CHECK(sum_reuse < sum_ris / 4.0);
    CHECK(s->device().validationMessageCount() == 0);
}

TEST_CASE("restir-di: an orbiting camera's reuse stays below RIS alone on every frame") {
    test::TempDir dir;
    const auto scene = writeFloorScene(dir);
    auto s = restirSession(scene, 1);
    auto other = restirSession(scene, 1);  // brute force and RIS alone: no history of its own
    const auto lights = manyLights();
    constexpr uint32_t kFrames = 24;
    constexpr float kStepDegrees = 4.0f;  // ~0.5 m of eye travel a frame: pixels move 5-10 px
    std::vector<double> reuse, ris;
    s->renderer().setToggles(restirToggles(true, 2, false));
    for (uint32_t f = 0; f < kFrames; ++f) {
        const auto views = test::requestsFor({orbitCamera(kStepDegrees * float(f))}, kW, kH);
        const Texels img = renderRestir(s->renderer(), views, lights)[0];
        other->renderer().setToggles(restirToggles(false, 0, true));
        const Texels ref = renderRestir(other->renderer(), views, lights)[0];
        other->renderer().setToggles(restirToggles(false, 0, false));
        ris.push_back(relMse(renderRestir(other->renderer(), views, lights)[0], ref));
        reuse.push_back(relMse(img, ref));
    }
    double worst_ratio = 0.0;
    for (uint32_t f = 0; f < kFrames; ++f) worst_ratio = std::max(worst_ratio, reuse[f] / ris[f]);
    std::vector<double> sorted_reuse(reuse.begin() + 8, reuse.end()),
        sorted_ris(ris.begin() + 8, ris.end());
    std::sort(sorted_reuse.begin(), sorted_reuse.end());
    std::sort(sorted_ris.begin(), sorted_ris.end());
    const double med_reuse = sorted_reuse[sorted_reuse.size() / 2];
    const double med_ris = sorted_ris[sorted_ris.size() / 2];
    MESSAGE("orbit " << kStepDegrees << " deg a frame, per-frame relMSE medians of frames 9-24: "
                     << "reuse " << med_reuse << ", RIS alone " << med_ris << " (ratio "
                     << med_ris / med_reuse << "); worst frame reuse/RIS " << worst_ratio);
    // Measured: 16.3x lower (worst frame 0.10x RIS); with the depth/normal rejection off
    // (disoccluded pixels keep another surface's reservoirs) 9.3x; with the reprojection
    // ignoring motion (before the history kept temporal reservoirs only) 0.30x, worst frame 15x
    // RIS. Deterministic seeds on one device: the bound sits between.
    CHECK(worst_ratio < 0.75);
    CHECK(med_reuse < med_ris / 12.0);
    CHECK(s->device().validationMessageCount() == 0);
    CHECK(other->device().validationMessageCount() == 0);
}
