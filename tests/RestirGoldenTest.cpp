// Goldens of the ReSTIR tiers on the arena (tests/golden/README.md): restir-di (biased, the
// tier's default) and restir-gi, each from a fresh session after a fixed number of still
// frames, so the reservoirs' random numbers (seeded by pixel, frame index and pass) and the
// history they build are the same every run; rt-shadows' arena golden is RtShadowsTest's
// (RtShadowsArena.png). 160x90 on lavapipe 25 (ray query; restir-gi's golden by RT pipeline
// too, the path of the H100's driver), validation on.
#include <doctest/doctest.h>

#include "GpuTestUtil.h"
#include "image/ImageCompare.h"
#include "render/Camera.h"
#include "session/TierCalibration.h"

using namespace lantern;

namespace {

constexpr uint32_t kW = 160, kH = 90;
// Enough frames for temporal reuse to fill the reservoirs (M reaches 20 x 32 in ~20; 12
// already shows the reused image) while staying within the 32.
constexpr uint32_t kFrames = 12;

Image8 tierImage(tier::Tier t, vk::RayPathRequest path = vk::RayPathRequest::Auto) {
    auto desc = test::sessionDesc(test::defaultScene(), 1, kW, kH);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.device.rt_path = path;
    auto s = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(s.ok(), (s.ok() ? "" : s.error()));
    render::Renderer& r = (*s)->renderer();
    if (path == vk::RayPathRequest::Pipeline) REQUIRE(r.rtPath() == vk::RayPath::Pipeline);
    REQUIRE(r.restirGiAvailable());
    session::applyTier(r, t);
    const SceneData& sd = (*s)->scene();
    const render::Camera camera = render::orbitCameras(sd.bounds_min, sd.bounds_max, 1).front();
    const Image8 image = test::renderFrames(r, test::requestsFor({camera}, kW, kH), kFrames).at(0);
    CHECK((*s)->device().validationMessageCount() == 0);
    return image;
}

// The tolerance: lavapipe draws these the same each run (two sessions: identical), but a
// reservoir picks its sample by comparing floats, so another LLVM or CPU may flip a few
// pixels' choice — each such pixel differs by a whole light sample. Up to 2 % of the pixels
// may differ by more than 8/255; the RMSE bound catches a broad change (a light lost, the
// weights' normalisation off by a factor) that such flips do not make.
constexpr GoldenTolerance kTolerance{2.0, 0.02, 8};

void checkTierGolden(const Image8& image, const char* name) {
    const auto golden = std::filesystem::path(LANTERN_SOURCE_DIR) / "tests" / "golden" /
                        (std::string(name) + ".png");
    const auto out = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "golden";
    auto checked = checkGolden(image, golden, out, kTolerance);
    CHECK_MESSAGE(checked.ok(), (checked.ok() ? "" : checked.error()));
}

}  // namespace

TEST_CASE("restir goldens: restir-di (biased) on the arena after 12 still frames") {
    const Image8 di = tierImage(tier::Tier::RestirDi);
    // Deterministic here: a second fresh session draws the same image.
    const Image8 again = tierImage(tier::Tier::RestirDi);
    const CompareResult same = compareImages(di, again, 0);
    MESSAGE("restir-di twice: rmse " << same.rmse << ", share over 0: " << same.share_over);
    CHECK(same.rmse == 0.0);
    checkTierGolden(di, "RestirDiArena");
}

TEST_CASE("restir goldens: restir-gi on the arena after 12 still frames") {
    checkTierGolden(tierImage(tier::Tier::RestirGi), "RestirGiArena");
}

TEST_CASE("restir goldens: restir-gi by RT pipeline matches the same golden") {
    checkTierGolden(tierImage(tier::Tier::RestirGi, vk::RayPathRequest::Pipeline), "RestirGiArena");
}
