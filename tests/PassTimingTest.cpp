// PassTiming::Fences (render/Renderer.h): the frame cut at every timing mark into its own
// submit and waited for. On lavapipe the only way to time compute dispatches (the
// rt-shadows ray-query pass here): the picture must not change, validation stays silent,
// and every pass gets a time that adds up. Sizes stay at 320x180, a few frames.
#include <doctest/doctest.h>

#include <numeric>

#include "GpuTestUtil.h"
#include "image/ImageCompare.h"
#include "render/Camera.h"
#include "session/RenderSession.h"
#include "session/TierCalibration.h"
#include "tier/TierPolicy.h"

using namespace lantern;

namespace {

constexpr uint32_t kW = 320, kH = 180;

struct Run {
    std::vector<Image8> images;
    render::FrameTimings last;
};

Run renderRun(render::Renderer& renderer, const std::vector<render::ViewRequest>& requests,
              uint32_t frames) {
    Run run;
    run.images.resize(requests.size());
    auto keep = [&](const render::CompletedFrame& frame) {
        run.last = frame.timings;
        for (const auto& view : frame.images) {
            Image8& img = run.images[view.view];
            img.width = view.width;
            img.height = view.height;
            img.rgba.assign(view.rgba, view.rgba + size_t(view.width) * view.height * 4);
        }
    };
    for (uint32_t f = 0; f < frames; ++f) renderer.render(requests, keep);
    renderer.flush(keep);
    return run;
}

double sum(const std::vector<double>& v) {
    return std::accumulate(v.begin(), v.end(), 0.0);
}

}  // namespace

TEST_CASE("pass timing: fences time every pass of an rt-shadows frame and draw the same image") {
    auto desc = test::sessionDesc(test::defaultScene(), 2, kW, kH);
    desc.device.ray_tracing = vk::RayTracing::On;
    desc.device.rt_path = vk::RayPathRequest::Query;
    auto made = session::RenderSession::create(desc);
    REQUIRE_MESSAGE(made.ok(), (made.ok() ? "" : made.error()));
    session::RenderSession& s = *made.value();
    REQUIRE(s.renderer().rtShadowsAvailable());
    session::applyTier(s.renderer(), tier::Tier::RtShadows);
    const auto cameras = render::orbitCameras(s.scene().bounds_min, s.scene().bounds_max, 2);
    const auto requests = test::requestsFor(cameras, kW, kH);

    CHECK(s.renderer().passTiming() == render::PassTiming::Timestamps);
    const Run stamped = renderRun(s.renderer(), requests, 3);
    s.renderer().setPassTiming(render::PassTiming::Fences);
    const Run fenced = renderRun(s.renderer(), requests, 3);
    s.renderer().setPassTiming(render::PassTiming::Timestamps);
    const Run again = renderRun(s.renderer(), requests, 1);
    CHECK(s.device().validationMessageCount() == 0);

    for (size_t v = 0; v < requests.size(); ++v) {
        const CompareResult same = compareImages(stamped.images[v], fenced.images[v], 0);
        MESSAGE("view " << v << " timestamps vs fences: rmse " << same.rmse << ", max "
                        << same.max_diff);
        CHECK(same.rmse < 0.01);
        CHECK(same.max_diff <= 1);
    }
    CHECK_FALSE(stamped.last.fenced);
    CHECK_FALSE(again.last.fenced);  // back to queries from the next frame
    const render::FrameTimings& t = fenced.last;
    REQUIRE(t.valid);
    REQUIRE(t.fenced);
    REQUIRE(t.rt_shadow_ms.size() == requests.size());
    for (size_t v = 0; v < requests.size(); ++v) {
        MESSAGE("view " << v << ": G-buffer " << t.gbuffer_ms[v] << " ms, shadow rays "
                        << t.rt_shadow_ms[v] << " ms (timestamps said "
                        << stamped.last.rt_shadow_ms[v] << "), forward " << t.forward_ms[v]
                        << ", tonemap " << t.tonemap_ms[v] << ", readback " << t.readback_ms[v]);
        // Every pass did work and was waited for: a time above zero for each.
        CHECK(t.gbuffer_ms[v] > 0.0);
        CHECK(t.rt_shadow_ms[v] > 0.0);
        CHECK(t.tonemap_ms[v] > 0.0);
        CHECK(t.readback_ms[v] > 0.0);
        // The view's span holds its G-buffer and ray passes (lighting and blended follow).
        CHECK(t.forward_ms[v] > t.gbuffer_ms[v] + t.rt_shadow_ms[v]);
    }
    CHECK(t.tlas_ms > 0.0);
    // The frame's span holds all of its passes; the marks are serial, so nothing overlaps.
    const double parts =
        t.tlas_ms + t.shadow_ms + sum(t.forward_ms) + sum(t.tonemap_ms) + sum(t.readback_ms);
    MESSAGE("fenced frame " << t.gpu_total_ms << " ms, its passes " << parts << " ms");
    CHECK(t.gpu_total_ms >= parts - 1e-6);
}
