#include "app/TierBench.h"

#include <cstdio>
#include <iostream>

#include "session/TierCalibration.h"
#include "tier/TierPolicy.h"

namespace lantern::app {

namespace {

using nlohmann::json;

// Every size's cases for the tiers in `possible`; false (and the message) on failure.
bool measureSize(session::RenderSessionDesc desc, Size size, uint32_t frames,
                 const std::vector<tier::Possibility>& possible, json& tiers, bool as_json) {
    desc.renderer.max_views = 4;
    desc.renderer.max_width = size.width;
    desc.renderer.max_height = size.height;
    auto s = session::RenderSession::create(desc);
    if (!s) {
        std::fprintf(stderr, "lantern bench: %s\n", s.error().c_str());
        return false;
    }
    for (size_t t = 0; t < possible.size(); ++t) {
        if (!possible[t].possible) continue;
        const tier::Tier which = possible[t].tier;
        if (which == tier::Tier::RtShadows && !(*s)->renderer().rtShadowsAvailable()) continue;
        if (which == tier::Tier::RestirDi && !(*s)->renderer().restirAvailable()) continue;
        session::applyTier((*s)->renderer(), which);
        tiers[t]["rt_path"] =
            which == tier::Tier::Raster ? "none" : vk::rayPathName((*s)->renderer().rtPath());
        for (uint32_t views : {1u, 4u}) {
            json r = runRenderCase(**s, {views, size}, frames, 5);
            if (!as_json)
                std::printf("%-10s %ux%u %u view(s): host %.2f ms, GPU %.2f ms\n",
                            tier::tierName(possible[t].tier), size.width, size.height, views,
                            r["host_frame_ms_median"].get<double>(),
                            r["gpu_frame_ms_median"].get<double>());
            tiers[t]["cases"].push_back(std::move(r));
        }
    }
    return true;
}

}  // namespace

int benchTiers(const session::RenderSessionDesc& given, uint32_t frames,
               const std::vector<Size>& sizes, bool as_json) {
    session::RenderSessionDesc session = given;
    session.device.ray_tracing = vk::RayTracing::On;  // every tier the device can draw is measured
    vk::DeviceDesc probe = session.device;
    probe.quiet = true;
    auto device = vk::Device::create(probe);
    if (!device) {
        std::fprintf(stderr, "lantern bench: %s\n", device.error().c_str());
        return 1;
    }
    const vk::PhysicalDeviceInfo info = (*device)->info();
    device->reset();
    const auto possible = tier::possibleTiers(session::tierCapabilities(info));
    json tiers = json::array();
    for (const auto& p : possible) {
        tiers.push_back({{"tier", tier::tierName(p.tier)},
                         {"possible", p.possible},
                         {"rt_path", tier::rtPathName(p.path)},
                         {"reason", p.reason},
                         {"cases", json::array()}});
    }
    for (const Size& size : sizes)
        if (!measureSize(session, size, frames, possible, tiers, as_json)) return 1;
    const json out = {{"schema", "lantern.bench.tiers/1"},
                      {"device", info.name},
                      {"device_type", vk::deviceTypeName(info.type)},
                      {"driver", session::calibrationKey(info).driver},
                      {"scene", session.scene.string()},
                      {"frames", frames},
                      {"tiers", tiers}};
    if (as_json) std::cout << out.dump(2) << "\n";
    return 0;
}

}  // namespace lantern::app
