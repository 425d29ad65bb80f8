// The CPU-host renderer keeps the picture (issue: a playable CPU host): clustered point
// lights against the brute-force reference (every light at every pixel, no culling, no
// cap), and the cached static shadow map against every caster redrawn, both in the
// arena with bots playing (fireflies, lanterns and players move).
#include <doctest/doctest.h>

#include <algorithm>

#include "GpuTestUtil.h"
#include "image/ImageCompare.h"
#include "session/GameHost.h"

using namespace lantern;

namespace {

constexpr uint32_t kWidth = 640, kHeight = 360;  // two views of 320x360

struct Played {
    Image8 image;
    uint32_t max_lights_per_cluster = 0;
    uint64_t dropped = 0;
    uint32_t validation_messages = 0;
};

Played play(const render::RendererDesc& renderer, const render::RenderToggles& toggles,
            uint32_t frames) {
    session::GameHostDesc desc;
    desc.local_players = 2;
    desc.max_view_width = kWidth / 2;
    desc.max_view_height = kHeight;
    desc.bots = true;
    desc.bot_seed = 3;
    desc.content_dir = test::defaultScene().parent_path();
    desc.device.validation = true;
    desc.device.quiet = true;
    desc.renderer = renderer;
    auto host = session::GameHost::create(desc);
    REQUIRE_MESSAGE(host.ok(), (host.ok() ? "" : host.error()));
    (*host)->session().renderer().setToggles(toggles);
    const auto rects = session::splitLayout(2, kWidth, kHeight);
    Played out;
    auto keep = [&](const render::CompletedFrame& f) {
        out.image = session::composeViews(f, rects, kWidth, kHeight);
        out.max_lights_per_cluster =
            std::max(out.max_lights_per_cluster, f.timings.max_lights_per_cluster);
        out.dropped += f.timings.light_entries_dropped;
    };
    for (uint32_t i = 0; i < frames; ++i) (*host)->frame(1.0 / 60.0, rects, nullptr, keep);
    (*host)->session().renderer().flush(keep);
    out.validation_messages = (*host)->session().device().validationMessageCount();
    return out;
}

// The default golden tolerance of image/ImageCompare.h (tests/golden/README.md).
bool withinGoldenTolerance(const CompareResult& d) {
    const GoldenTolerance t;
    return !d.size_mismatch && d.rmse <= t.max_rmse && d.share_over <= t.max_share_over;
}

}  // namespace

TEST_CASE("lighting: clustered point lights match the brute-force reference in the arena") {
    render::RendererDesc clustered;
    render::RendererDesc reference;
    reference.reference_lights = true;
    const uint32_t frames = 40;
    const Played a = play(clustered, {}, frames);
    const Played b = play(reference, {}, frames);
    CHECK(a.validation_messages == 0);
    CHECK(a.dropped == 0);
    const CompareResult d = compareImages(a.image, b.image);
    INFO("rmse " << d.rmse << ", " << d.share_over * 100 << " % of pixels off");
    CHECK(withinGoldenTolerance(d));
    // The comparison notices missing light: the same frames with each cluster cut to half
    // its longest list (the faintest dropped) must fail it, as today's 32-a-tile cap did.
    REQUIRE(a.max_lights_per_cluster >= 2);
    render::RendererDesc capped;
    capped.cluster_light_cap = a.max_lights_per_cluster / 2;
    const Played c = play(capped, {}, frames);
    CHECK(c.dropped > 0);
    const CompareResult dc = compareImages(c.image, b.image);
    INFO("capped at " << capped.cluster_light_cap << ": rmse " << dc.rmse << ", "
                      << dc.share_over * 100 << " % off");
    CHECK_FALSE(withinGoldenTolerance(dc));
}

// The compute cluster build (ClusterBuildPass, forced on lavapipe) draws the CPU build's
// image, and so passes the same reference comparison.
TEST_CASE("lighting: compute-built clusters draw the CPU-built image and match the reference") {
    render::RenderToggles gpu;
    gpu.cluster_build = render::ClusterBuild::Gpu;
    render::RenderToggles cpu;
    cpu.cluster_build = render::ClusterBuild::Cpu;
    render::RendererDesc reference;
    reference.reference_lights = true;
    const uint32_t frames = 40;
    const Played a = play({}, gpu, frames);
    const Played b = play({}, cpu, frames);
    const Played r = play(reference, {}, frames);
    CHECK(a.validation_messages == 0);
    CHECK(a.dropped == 0);
    CHECK(a.max_lights_per_cluster == b.max_lights_per_cluster);
    const CompareResult d = compareImages(a.image, b.image);
    INFO("compute vs CPU clusters: rmse " << d.rmse << ", max " << d.max_diff);
    CHECK(d.rmse == doctest::Approx(0.0));
    const CompareResult dr = compareImages(a.image, r.image);
    INFO("compute clusters vs reference: rmse " << dr.rmse << ", " << dr.share_over * 100
                                                << " % of pixels off");
    CHECK(withinGoldenTolerance(dr));
}

TEST_CASE("shadows: the cached static shadow map gives the image of every caster redrawn") {
    const uint32_t frames = 40;  // players walk: their shadows move over cached texels
    render::RenderToggles cached;
    render::RenderToggles redrawn;
    redrawn.static_shadow_cache = false;
    const Played a = play({}, cached, frames);
    const Played b = play({}, redrawn, frames);
    const CompareResult d = compareImages(a.image, b.image);
    INFO("rmse " << d.rmse << ", max " << d.max_diff);
    CHECK(d.rmse == doctest::Approx(0.0));
}
