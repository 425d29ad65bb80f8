#include "session/TierCalibration.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "render/Camera.h"
#include "vk/Device.h"

namespace lantern::session {

namespace {

using nlohmann::json;

std::string buildId() {
    char exe[4096];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return "unknown-build";
    exe[n] = '\0';
    struct stat st {};
    if (stat(exe, &st) != 0) return "unknown-build";
    return std::to_string(uint64_t(st.st_size)) + "@" + std::to_string(uint64_t(st.st_mtime));
}

struct Shape {
    uint32_t views, width, height;
};

// The median host frame time of `shape` on the session's renderer at its current tier.
double measureShape(RenderSession& session, const Shape& shape, const TierCalibrationDesc& d) {
    const auto& scene = session.scene();
    auto cameras = render::orbitCameras(scene.bounds_min, scene.bounds_max, shape.views);
    std::vector<render::ViewRequest> requests;
    for (const auto& cam : cameras)
        requests.push_back({cam, shape.width, shape.height, true, uint32_t(requests.size())});
    auto& renderer = session.renderer();
    const render::FrameCallback ignore = [](const render::CompletedFrame&) {};
    renderer.flush(ignore);
    std::vector<double> ms;
    auto last = std::chrono::steady_clock::now();
    for (uint32_t i = 0; i < d.warmup + d.frames; ++i) {
        renderer.render(requests, ignore);
        const auto now = std::chrono::steady_clock::now();
        // Steady state: render() returns once the slot two frames back is free, so the
        // time between returns is the host's frame time (as `bench --render` measures).
        if (i >= d.warmup)
            ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
        last = now;
    }
    renderer.flush(ignore);
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

// The tiers to measure: possible on the device and drawable by this renderer (rt-shadows
// needs a device created with a ray path: DeviceDesc::ray_tracing).
std::vector<tier::Tier> drawableTiers(const tier::Capabilities& caps,
                                      const render::Renderer& renderer) {
    std::vector<tier::Tier> tiers;
    for (const auto& p : tier::possibleTiers(caps)) {
        if (!p.possible) continue;
        if (p.tier == tier::Tier::RtShadows && !renderer.rtShadowsAvailable()) continue;
        if (p.tier == tier::Tier::RestirDi && !renderer.restirAvailable()) continue;
        if (p.tier == tier::Tier::RestirGi && !renderer.restirGiAvailable()) continue;
        tiers.push_back(p.tier);
    }
    return tiers;
}

bool hasSamples(const tier::Calibration& c, tier::Tier t) {
    for (const auto& s : c.samples)
        if (s.tier == t) return true;
    return false;
}

}  // namespace

void applyTier(render::Renderer& renderer, tier::Tier t) {
    render::RenderToggles toggles = renderer.toggles();
    toggles.rt_shadows = t == tier::Tier::RtShadows && renderer.rtShadowsAvailable();
    toggles.restir_di = t == tier::Tier::RestirDi && renderer.restirAvailable();
    toggles.restir_gi = t == tier::Tier::RestirGi && renderer.restirGiAvailable();
    renderer.setToggles(toggles);
}

vk::RayTracing hostRayTracing(std::optional<tier::Tier> forced, bool calibrate) {
    if (forced) return *forced == tier::Tier::Raster ? vk::RayTracing::Off : vk::RayTracing::On;
    return calibrate ? vk::RayTracing::OnGpu : vk::RayTracing::Off;
}

tier::Capabilities tierCapabilities(const vk::PhysicalDeviceInfo& info) {
    tier::Capabilities c;
    c.device_name = info.name;
    c.kind =
        info.type == VK_PHYSICAL_DEVICE_TYPE_CPU ? tier::DeviceKind::Cpu : tier::DeviceKind::Gpu;
    c.vulkan_1_3 = info.api_version >= VK_API_VERSION_1_3;
    c.dynamic_rendering = info.dynamic_rendering;
    c.synchronization2 = info.synchronization2;
    c.descriptor_indexing = info.descriptor_indexing;
    c.buffer_device_address = info.buffer_device_address;
    c.acceleration_structure = info.acceleration_structure;
    c.ray_query = info.ray_query;
    c.ray_tracing_pipeline = info.ray_tracing_pipeline;
    // The renderer draws raster, rt-shadows, restir-di and restir-gi (each by ray query or RT
    // pipeline).
    c.implemented = {true, true, true, true};
    return c;
}

tier::CalibrationKey calibrationKey(const vk::PhysicalDeviceInfo& info) {
    tier::CalibrationKey k;
    k.device = info.name;
    k.vendor_id = info.vendor_id;
    k.device_id = info.device_id;
    k.driver = info.driver_name + " " +
               vk::driverVersionString(info.vendor_id, info.driver_version) + " (" +
               info.driver_info + ")";
    k.build = buildId();
    return k;
}

Result<TierCalibrationOutcome> calibrateTiers(RenderSession& session,
                                              const TierCalibrationDesc& desc) {
    const vk::PhysicalDeviceInfo& info = session.device().info();
    const tier::Capabilities caps = tierCapabilities(info);
    TierCalibrationOutcome out;
    const tier::CalibrationCache cache(desc.cache_dir.empty() ? tier::defaultCacheDir()
                                                              : desc.cache_dir);
    tier::CalibrationKey key = calibrationKey(info);
    // The ray path is part of what was measured (--rt-path pipeline costs differ).
    key.build += std::string(" rays=") + vk::rayPathName(session.renderer().rtPath());
    out.cache_file = cache.file(key);
    const std::vector<tier::Tier> tiers = drawableTiers(caps, session.renderer());
    if (desc.use_cache) {
        tier::CacheLookup lookup = cache.load(key);
        out.cache_reason = lookup.reason;
        for (tier::Tier t : tiers) {
            if (lookup.hit && !hasSamples(*lookup.hit, t)) {
                out.cache_reason += std::string("; it has no ") + tier::tierName(t) + " samples";
                lookup.hit.reset();
            }
        }
        if (lookup.hit) {
            out.calibration = std::move(*lookup.hit);
            out.source = "cache";
            return out;
        }
    } else {
        out.cache_reason = "not read (asked to measure)";
    }
    const auto& rd = session.renderer().desc();
    std::vector<Shape> shapes = {
        {1, std::min(640u, rd.max_width), std::min(360u, rd.max_height)},
        {std::min(2u, rd.max_views), std::min(320u, rd.max_width), std::min(180u, rd.max_height)}};
    if (tiers.empty())
        return makeError("calibration: cannot host: " + tier::possibleTiers(caps)[0].reason);
    out.calibration.key = key;
    out.calibration.frames = desc.frames;
    const uint32_t total = uint32_t(tiers.size() * shapes.size());
    uint32_t step = 0;
    const render::RenderToggles before = session.renderer().toggles();
    for (tier::Tier t : tiers) {
        applyTier(session.renderer(), t);
        // Shader warm-up first: lavapipe compiles on first use, and a pipeline's variants
        // can compile over several frames; every shape's frames are then steady.
        TierCalibrationDesc warm = desc;
        warm.frames = 1;
        for (const Shape& s : shapes) measureShape(session, s, warm);
        for (const Shape& s : shapes) {
            ++step;
            if (desc.progress)
                std::fprintf(stderr, "\rcalibrating %s %u/%u: %u view(s) of %ux%u ...   ",
                             tier::tierName(t), step, total, s.views, s.width, s.height);
            const double median = measureShape(session, s, desc);
            out.calibration.samples.push_back({t, s.views, s.width, s.height, median});
        }
    }
    session.renderer().setToggles(before);
    if (desc.progress)
        std::fprintf(stderr, "\rcalibrated %u tier(s) in %u shapes%24s\n", uint32_t(tiers.size()),
                     total, "");
    out.source = "measured";
    if (auto stored = cache.store(out.calibration); !stored)
        out.cache_reason += "; not cached: " + stored.error();
    return out;
}

std::string checkForcedTier(RenderSession& session, std::optional<tier::Tier> forced) {
    if (!forced) return {};
    const std::string flag = "--tier " + std::string(tier::tierName(*forced)) + ": ";
    const tier::Capabilities caps = tierCapabilities(session.device().info());
    if (auto why = tier::TierPolicy::checkForced(caps, *forced); !why.empty()) return flag + why;
    if (*forced == tier::Tier::RtShadows && !session.renderer().rtShadowsAvailable())
        return flag + "the device was created without ray tracing";
    if (*forced == tier::Tier::RestirDi && !session.renderer().restirAvailable())
        return flag + session.renderer().restirBlocker();
    if (*forced == tier::Tier::RestirGi && !session.renderer().restirGiAvailable())
        return flag + session.renderer().restirGiBlocker();
    return {};
}

Result<HostTier> startHostTier(RenderSession& session, const TierCalibrationDesc& desc,
                               std::optional<tier::Tier> forced, const tier::Workload& work,
                               const TierCalibrationOutcome* known) {
    const tier::Capabilities caps = tierCapabilities(session.device().info());
    if (auto why = checkForcedTier(session, forced); !why.empty()) return makeError(why);
    auto outcome = known ? Result<TierCalibrationOutcome>(*known) : calibrateTiers(session, desc);
    if (!outcome) return makeError(outcome.error());
    HostTier h;
    h.calibration = std::move(*outcome);
    h.costs = h.calibration.calibration.costs();
    tier::TierPolicy policy(caps, h.costs, forced);
    h.decision = policy.decide(work);
    applyTier(session.renderer(), h.decision.tier);
    std::fprintf(stderr, "tier %s at scale %.3g (calibration %s): %s\n",
                 tier::tierName(h.decision.tier), h.decision.scale, h.calibration.source.c_str(),
                 h.decision.reasonLine().c_str());
    return h;
}

json decisionJson(const tier::Decision& d, const std::vector<tier::TierCost>& costs) {
    json per_tier = json::array();
    for (const auto& c : costs) {
        per_tier.push_back({{"tier", tier::tierName(c.tier)},
                            {"per_view_ms", c.per_view_ms},
                            {"per_mpix_ms", c.per_mpix_ms},
                            {"ms_1_view_640x360", c.predict(1, 0.2304)},
                            {"ms_4_views_640x360", c.predict(4, 4 * 0.2304)}});
    }
    return {{"chosen_tier", tier::tierName(d.tier)},
            {"rt_path", tier::rtPathName(d.path)},
            {"scale", d.scale},
            {"policy_scale", d.policy_scale},
            {"predicted_ms", d.predicted_ms},
            {"budget_ms", d.budget_ms},
            {"forced", d.forced},
            {"floor", d.floor},
            {"can_host", d.can_host},
            {"tier_reason", d.reasonLine()},
            {"reasons", d.reasons},
            {"tier_costs", per_tier}};
}

}  // namespace lantern::session
