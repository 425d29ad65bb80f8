// Golden images of Khronos samples on lavapipe, with a stated metric: RMSE over RGB
// (0..255) and the share of pixels off by more than 8/255, both bounded. On failure
// the actual and a diff image go to build/test-output/golden (approve with
// tools/approve-goldens.sh). The mutation cases prove the metric bites: a renderer
// without Fresnel or without normal maps must fail the same goldens.
#include <doctest/doctest.h>

#include "GpuTestUtil.h"
#include "image/ImageCompare.h"
#include "shared/Gpu.h"

using namespace lantern;

namespace {

constexpr uint32_t kWidth = 320;
constexpr uint32_t kHeight = 180;
const GoldenTolerance kTolerance{1.0, 0.003, 8};

std::filesystem::path goldenPath(const std::string& name) {
    return std::filesystem::path(LANTERN_SOURCE_DIR) / "tests" / "golden" / (name + ".png");
}

std::filesystem::path outDir() {
    return std::filesystem::path(LANTERN_BINARY_DIR) / "test-output" / "golden";
}

Image8 renderSample(const std::string& model, uint32_t mutations, uint32_t* validation_messages) {
    auto session = session::RenderSession::create(
        test::sessionDesc(test::samplePath(model), 1, kWidth, kHeight, mutations));
    REQUIRE_MESSAGE(session.ok(), (session.ok() ? "" : session.error()));
    const auto& scene = (*session)->scene();
    const auto cameras = render::orbitCameras(scene.bounds_min, scene.bounds_max, 1);
    auto images =
        test::renderFrames((*session)->renderer(), test::requestsFor(cameras, kWidth, kHeight));
    *validation_messages = (*session)->device().validationMessageCount();
    return images.at(0);
}

void checkSample(const std::string& model) {
    uint32_t messages = 0;
    const Image8 actual = renderSample(model, 0, &messages);
    CHECK(messages == 0);
    auto result = checkGolden(actual, goldenPath(model), outDir(), kTolerance);
    CHECK_MESSAGE(result.ok(), (result.ok() ? "" : result.error()));
}

// The mutated renderer must miss the golden: compare without writing anything.
void checkMutationFails(const std::string& model, uint32_t mutation) {
    uint32_t messages = 0;
    const Image8 mutated = renderSample(model, mutation, &messages);
    auto golden = readPng(goldenPath(model));
    REQUIRE_MESSAGE(golden.ok(), (golden.ok() ? "" : golden.error()));
    const CompareResult diff = compareImages(mutated, *golden, kTolerance.threshold);
    MESSAGE(model << " mutation " << mutation << ": rmse " << diff.rmse << ", share over "
                  << diff.share_over);
    CHECK((diff.rmse > kTolerance.max_rmse || diff.share_over > kTolerance.max_share_over));
}

}  // namespace

TEST_CASE("golden: DamagedHelmet") {
    checkSample("DamagedHelmet");
}
TEST_CASE("golden: NormalTangentTest") {
    checkSample("NormalTangentTest");
}
TEST_CASE("golden: AlphaBlendModeTest") {
    checkSample("AlphaBlendModeTest");
}
TEST_CASE("golden: TextureCoordinateTest") {
    checkSample("TextureCoordinateTest");
}
TEST_CASE("golden: MetalRoughSpheresNoTextures") {
    checkSample("MetalRoughSpheresNoTextures");
}

TEST_CASE("golden metric bites: no Fresnel fails MetalRoughSpheresNoTextures") {
    checkMutationFails("MetalRoughSpheresNoTextures", LANTERN_MUTATE_NO_FRESNEL);
}
TEST_CASE("golden metric bites: no Fresnel fails DamagedHelmet") {
    checkMutationFails("DamagedHelmet", LANTERN_MUTATE_NO_FRESNEL);
}
TEST_CASE("golden metric bites: no normal map fails NormalTangentTest") {
    checkMutationFails("NormalTangentTest", LANTERN_MUTATE_NO_NORMAL_MAP);
}
