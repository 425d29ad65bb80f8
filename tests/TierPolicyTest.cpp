// The tier policy (DESIGN §7) on the capability sets the issue names, its hysteresis,
// the calibration cache and the score made from it. Pure: no device.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "tier/Calibration.h"
#include "tier/TierPolicy.h"

using namespace lantern::tier;

namespace {

Capabilities raster13(const char* name, DeviceKind kind) {
    Capabilities c;
    c.device_name = name;
    c.kind = kind;
    c.vulkan_1_3 = c.dynamic_rendering = c.synchronization2 = c.descriptor_indexing = true;
    c.buffer_device_address = true;
    return c;
}

// lavapipe 22 (Debian 12): Vulkan 1.3 but no descriptor indexing → cannot host.
Capabilities lavapipe22() {
    Capabilities c = raster13("llvmpipe (LLVM 15)", DeviceKind::Cpu);
    c.descriptor_indexing = false;
    return c;
}
// lavapipe 25: ray queries and RT pipelines, on a CPU.
Capabilities lavapipe25() {
    Capabilities c = raster13("llvmpipe (LLVM 19)", DeviceKind::Cpu);
    c.acceleration_structure = c.ray_query = c.ray_tracing_pipeline = true;
    return c;
}
// NVIDIA's driver 580 on an H100: RT pipeline, no ray query.
Capabilities nvidiaNoRayQuery() {
    Capabilities c = raster13("NVIDIA H100 80GB HBM3", DeviceKind::Gpu);
    c.acceleration_structure = c.ray_tracing_pipeline = true;
    return c;
}
Capabilities fullRtGpu() {
    Capabilities c = raster13("a full RT GPU", DeviceKind::Gpu);
    c.acceleration_structure = c.ray_query = c.ray_tracing_pipeline = true;
    return c;
}

Workload work(uint32_t views, uint32_t width, uint32_t height, double stream_scale = 1.0,
              const char* stream_reason = "") {
    Workload w;
    w.views = views;
    w.width = width;
    w.height = height;
    w.stream_scale = stream_scale;
    w.stream_reason = stream_reason;
    return w;
}

bool mentions(const Decision& d, const std::string& text) {
    return d.reasonLine().find(text) != std::string::npos;
}

// Costs as the calibration would fit them: all per megapixel (640x360 = 0.2304 Mpix).
std::vector<TierCost> perMpix(double raster_ms_640, double rt_ms_640) {
    return {{Tier::Raster, 0.0, raster_ms_640 / 0.2304},
            {Tier::RtShadows, 0.0, rt_ms_640 / 0.2304}};
}

}  // namespace

TEST_CASE("tier policy: lavapipe 22 cannot host, and says why") {
    const auto p = possibleTiers(lavapipe22());
    CHECK_FALSE(p[0].possible);
    CHECK(p[0].reason.find("descriptor indexing") != std::string::npos);
    CHECK_FALSE(p[1].possible);
    TierPolicy policy(lavapipe22(), perMpix(10, 20));
    const Decision d = policy.decide(work(1, 640, 360));
    CHECK_FALSE(d.can_host);
    CHECK(d.tier == Tier::Raster);
    CHECK(mentions(d, "cannot host: no descriptor indexing"));
    CHECK(TierPolicy::checkForced(lavapipe22(), Tier::Raster).find("descriptor indexing") !=
          std::string::npos);
}

TEST_CASE("tier policy: lavapipe 25 has RT on a CPU, only measured costs put it there") {
    const Capabilities caps = lavapipe25();
    const auto p = possibleTiers(caps);
    REQUIRE(p[1].possible);
    CHECK(p[1].path == RtPath::RayQuery);
    CHECK(p[1].reason.find("device type CPU") != std::string::npos);
    CHECK(p[2].possible);  // restir-di by ray query
    CHECK(p[2].path == RtPath::RayQuery);
    CHECK(p[3].possible);  // restir-gi by ray query
    CHECK(p[3].path == RtPath::RayQuery);
    {
        // 48 ms per view of rt-shadows: over the CPU's 33.3 ms budget at full scale, so the
        // scale drops first (0.75: 27 ms fits).
        TierPolicy policy(caps, perMpix(11, 48));
        const Decision d = policy.decide(work(1, 640, 360));
        CHECK(d.tier == Tier::RtShadows);
        CHECK(d.policy_scale == doctest::Approx(0.75));
        CHECK(mentions(d, "device type CPU: target 30 fps, budget 33.3 ms"));
    }
    {
        // Four views of 80 ms: rt-shadows does not fit even at the smallest scale → raster,
        // whose 44 ms fit at scale 0.75.
        TierPolicy policy(caps, perMpix(11, 80));
        const Decision d = policy.decide(work(4, 640, 360));
        CHECK(d.tier == Tier::Raster);
        CHECK(mentions(
            d, "rt-shadows 320.0 ms for 4 views at 640x360 > budget 33.3 ms even at scale 0.375"));
        CHECK(d.policy_scale == doctest::Approx(0.75));
        CHECK(d.predicted_ms <= d.budget_ms);
    }
    {
        // Nothing fits: the floor, said so.
        TierPolicy policy(caps, perMpix(200, 400));
        const Decision d = policy.decide(work(4, 1280, 720));
        CHECK(d.floor);
        CHECK(d.tier == Tier::Raster);
        CHECK(d.policy_scale == doctest::Approx(kScales.back()));
        CHECK(mentions(d, "nothing fits"));
    }
}

TEST_CASE("tier policy: NVIDIA without ray query takes the RT pipeline") {
    TierPolicy policy(nvidiaNoRayQuery(), perMpix(1.5, 3.0));
    const Decision d = policy.decide(work(4, 640, 360));
    CHECK(d.tier == Tier::RtShadows);
    CHECK(d.path == RtPath::Pipeline);
    CHECK(d.scale == 1.0);
    CHECK(mentions(d, "RT pipeline without ray query"));
    CHECK(mentions(d, "device type GPU: target 60 fps, budget 16.7 ms"));
}

TEST_CASE("tier policy: a full RT GPU uses ray queries, uncalibrated tiers are not affordable") {
    const Decision d = TierPolicy(fullRtGpu(), perMpix(1.0, 2.0)).decide(work(2, 1280, 720));
    CHECK(d.tier == Tier::RtShadows);
    CHECK(d.path == RtPath::RayQuery);
    const Decision only_raster =
        TierPolicy(fullRtGpu(), {{Tier::Raster, 0, 4}}).decide(work(1, 640, 360));
    CHECK(only_raster.tier == Tier::Raster);
    CHECK(mentions(only_raster, "rt-shadows not calibrated"));
}

TEST_CASE("tier policy: the stream's smaller scale wins and both reasons are kept") {
    TierPolicy policy(nvidiaNoRayQuery(), perMpix(1.5, 3.0));
    const Decision d = policy.decide(work(1, 640, 360, 0.5, "loss 8 %"));
    CHECK(d.tier == Tier::RtShadows);
    CHECK(d.policy_scale == 1.0);
    CHECK(d.scale == 0.5);
    CHECK(mentions(d, "stream wants scale 0.5 (loss 8 %)"));
    CHECK(mentions(d, "rt-shadows 3.0 ms"));
}

TEST_CASE("tier policy: costs near a threshold do not flap") {
    // rt-shadows at full scale sits at the budget (16.7 ms); its refreshed cost jitters
    // by +-4 % around it. Without hysteresis every other decision would change rung.
    const double budget = 1000.0 / 60.0;
    TierPolicy policy(nvidiaNoRayQuery(), perMpix(2.0, budget));
    const Decision first = policy.decide(work(1, 640, 360));
    uint32_t changes = 0;
    Decision last = first;
    for (int i = 0; i < 40; ++i) {
        const double jitter = (i % 2 == 0) ? 1.04 : 0.96;
        policy.setCost({Tier::RtShadows, 0.0, budget * jitter / 0.2304});
        const Decision d = policy.decide(work(1, 640, 360));
        changes += (d.tier != last.tier || d.policy_scale != last.policy_scale) ? 1 : 0;
        last = d;
    }
    CHECK(changes <= 1);  // at most the one step down when it first goes over
    CHECK(last.tier == Tier::RtShadows);
    // And a clear improvement is taken: the rung comes back once it fits with margin.
    policy.setCost({Tier::RtShadows, 0.0, budget * 0.5 / 0.2304});
    CHECK(policy.decide(work(1, 640, 360)).policy_scale == 1.0);
}

TEST_CASE("tier policy: --tier forces a possible tier and names why an impossible one is not") {
    CHECK(TierPolicy::checkForced(lavapipe25(), Tier::RtShadows).empty());
    const std::string why =
        TierPolicy::checkForced(raster13("llvmpipe", DeviceKind::Cpu), Tier::RtShadows);
    CHECK(why == "rt-shadows is not possible on llvmpipe: no VK_KHR_acceleration_structure");
    CHECK(TierPolicy::checkForced(fullRtGpu(), Tier::RestirGi).empty());
    // restir-gi by the RT pipeline too (its bounce by closest-hit shader, ShadowRayPipeline).
    CHECK(TierPolicy::checkForced(nvidiaNoRayQuery(), Tier::RestirGi).empty());
    CHECK(TierPolicy::checkForced(fullRtGpu(), Tier::RestirDi).empty());
    // restir-di by the RT pipeline where there is no ray query (the H100's driver).
    CHECK(TierPolicy::checkForced(nvidiaNoRayQuery(), Tier::RestirDi).empty());
    const auto nvidia = possibleTiers(nvidiaNoRayQuery());
    CHECK(nvidia[2].tier == Tier::RestirDi);
    CHECK(nvidia[2].possible);
    CHECK(nvidia[2].path == RtPath::Pipeline);
    CHECK(nvidia[3].tier == Tier::RestirGi);
    CHECK(nvidia[3].possible);
    CHECK(nvidia[3].path == RtPath::Pipeline);
    TierPolicy forced(lavapipe25(), perMpix(11, 480), Tier::RtShadows);
    const Decision d = forced.decide(work(1, 640, 360));
    CHECK(d.tier == Tier::RtShadows);  // even over budget
    CHECK(d.forced);
    CHECK(mentions(d, "forced by --tier rt-shadows"));
    CHECK(tierFromName("rt-shadows") == Tier::RtShadows);
    CHECK_FALSE(tierFromName("rtshadows").has_value());
}

TEST_CASE("tier policy: the cost fit recovers per-view and per-megapixel costs") {
    std::vector<CostSample> s = {{Tier::Raster, 1, 640, 360, 1.0 + 0.2304 * 40},
                                 {Tier::Raster, 4, 640, 360, 4.0 + 4 * 0.2304 * 40},
                                 {Tier::Raster, 1, 1280, 720, 1.0 + 0.9216 * 40}};
    const TierCost c = fitCost(Tier::Raster, s);
    CHECK(c.per_view_ms == doctest::Approx(1.0).epsilon(1e-6));
    CHECK(c.per_mpix_ms == doctest::Approx(40.0).epsilon(1e-6));
    const TierCost one = fitCost(Tier::Raster, {s[0]});
    CHECK(one.predict(1, 0.2304) == doctest::Approx(s[0].median_ms));
}

TEST_CASE("calibration cache: used, and invalidated by a driver or build change") {
    const auto dir = std::filesystem::temp_directory_path() / "lantern-tier-cache-test";
    std::filesystem::remove_all(dir);
    CalibrationCache cache(dir);
    Calibration c;
    c.key = {"llvmpipe (LLVM 19)", 0x10005, 0, "llvmpipe Mesa 25.0.7", "1234@5678"};
    c.frames = 5;
    c.samples = {{Tier::Raster, 1, 320, 180, 4.5}, {Tier::RtShadows, 1, 320, 180, 9.0}};
    CHECK(cache.load(c.key).reason.find("no cache file") == 0);
    REQUIRE(cache.store(c).ok());
    const CacheLookup hit = cache.load(c.key);
    REQUIRE(hit.hit.has_value());
    CHECK(hit.hit->samples.size() == 2);
    CHECK(hit.hit->samples[1].median_ms == 9.0);
    CHECK(hit.hit->costs().size() == 2);

    CalibrationKey new_driver = c.key;
    new_driver.driver = "llvmpipe Mesa 25.1.0";
    const CacheLookup stale = cache.load(new_driver);
    CHECK_FALSE(stale.hit.has_value());
    CHECK(stale.reason == "driver changed: llvmpipe Mesa 25.0.7 -> llvmpipe Mesa 25.1.0");
    CalibrationKey new_build = c.key;
    new_build.build = "1234@9999";
    CHECK(cache.load(new_build).reason == "build changed: 1234@5678 -> 1234@9999");

    // A garbled file is a miss, not a crash.
    std::ofstream(cache.file(c.key)) << "{ not json";
    CHECK_FALSE(cache.load(c.key).hit.has_value());
    std::filesystem::remove_all(dir);
}

TEST_CASE("host score from calibration: quantised headroom first, then the tier") {
    // raster 10.5 ms for 2 views at 640x360 → 95 fps → floor(8 log2 95.2) = 52 steps.
    const ScoreResult raster =
        scoreFromCalibration(lavapipe25(), {{Tier::Raster, 0, 10.5 / 0.4608}});
    CHECK(raster.tier == Tier::Raster);
    CHECK(raster.score == 1 + 4 * 52);
    CHECK(raster.frame_ms == doctest::Approx(10.5));
    // 2 % less does not move it here (the step is 9 % wide).
    CHECK(scoreFromCalibration(lavapipe25(), {{Tier::Raster, 0, 10.3 / 0.4608}}).score ==
          raster.score);
    // An affordable rt-shadows is the rung: +1 on the same headroom (raster 10 ms: 53 steps).
    const ScoreResult rt = scoreFromCalibration(
        lavapipe25(), {{Tier::Raster, 0, 10.0 / 0.4608}, {Tier::RtShadows, 0, 20.0 / 0.4608}});
    CHECK(rt.tier == Tier::RtShadows);
    CHECK(rt.score == 1 + 4 * 53 + 1);
    CHECK(rt.tier_ms == doctest::Approx(20.0));
    CHECK(rt.reason.find("best affordable rt-shadows 20.0 ms") != std::string::npos);
    // Over the CPU budget rt-shadows does not count.
    const ScoreResult over = scoreFromCalibration(
        lavapipe25(), {{Tier::Raster, 0, 10.0 / 0.4608}, {Tier::RtShadows, 0, 40.0 / 0.4608}});
    CHECK(over.tier == Tier::Raster);
    CHECK(over.score == 1 + 4 * 53);
    CHECK(scoreFromCalibration(lavapipe22(), {{Tier::Raster, 0, 1.0}}).score == 0);
    CHECK(scoreFromCalibration(lavapipe25(), {}).score == 0);  // raster not calibrated
}

TEST_CASE("host score order: a CPU that affords rays stays below a faster raster-only GPU") {
    // lavapipe-like: raster 25 ms and rt-shadows 30 ms for 2 views at 640x360, both
    // within the CPU's 33 ms budget.
    const ScoreResult cpu = scoreFromCalibration(
        lavapipe25(), {{Tier::Raster, 0, 25.0 / 0.4608}, {Tier::RtShadows, 0, 30.0 / 0.4608}});
    REQUIRE(cpu.tier == Tier::RtShadows);
    // A GPU without rays, twice the CPU's rate, and one just 10 % faster at raster.
    const Capabilities raster_gpu = raster13("a raster-only GPU", DeviceKind::Gpu);
    const ScoreResult gpu = scoreFromCalibration(raster_gpu, {{Tier::Raster, 0, 12.5 / 0.4608}});
    const ScoreResult close = scoreFromCalibration(raster_gpu, {{Tier::Raster, 0, 22.5 / 0.4608}});
    REQUIRE(gpu.tier == Tier::Raster);
    CHECK(gpu.score > cpu.score);
    CHECK(close.score > cpu.score);
    // A fast GPU at raster far outranks the CPU (the old "tier first" order put it below).
    CHECK(scoreFromCalibration(raster_gpu, {{Tier::Raster, 0, 2.0 / 0.4608}}).score >
          cpu.score + 100);
    // Between GPUs of the same raster rate the one that affords rt-shadows comes first...
    const ScoreResult rt_gpu = scoreFromCalibration(
        fullRtGpu(), {{Tier::Raster, 0, 2.0 / 0.4608}, {Tier::RtShadows, 0, 3.0 / 0.4608}});
    CHECK(rt_gpu.tier == Tier::RtShadows);
    CHECK(rt_gpu.score ==
          scoreFromCalibration(raster_gpu, {{Tier::Raster, 0, 2.0 / 0.4608}}).score + 1);
    // ... but never before a GPU a step faster.
    CHECK(scoreFromCalibration(raster_gpu, {{Tier::Raster, 0, 1.8 / 0.4608}}).score > rt_gpu.score);
    // A CPU faster than a weak GPU at raster does rank first: headroom is what the score is.
    CHECK(cpu.score > scoreFromCalibration(raster_gpu, {{Tier::Raster, 0, 40.0 / 0.4608}}).score);
}
