// `lantern caps`: the devices, their tier-deciding features, and the possible tiers.
#include <charconv>
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/RenderOptions.h"
#include "session/HostScore.h"
#include "session/RenderSession.h"
#include "session/TierCalibration.h"
#include "tier/TierPolicy.h"
#include "vk/Device.h"

namespace lantern::app {

namespace {

using nlohmann::json;

const char* vendorName(uint32_t id) {
    switch (id) {
        case 0x10DE:
            return "NVIDIA";
        case 0x1002:
            return "AMD";
        case 0x8086:
            return "Intel";
        case 0x10005:
            return "Mesa";
        case 0x13B5:
            return "ARM";
        case 0x5143:
            return "Qualcomm";
        default:
            return "unknown";
    }
}

// DESIGN §7: features make a tier possible (tier::possibleTiers); the calibration run
// decides what is affordable.
json tiers(const vk::PhysicalDeviceInfo& d) {
    json list = json::array();
    for (const auto& p : tier::possibleTiers(session::tierCapabilities(d))) {
        list.push_back({{"tier", tier::tierName(p.tier)},
                        {"possible", p.possible},
                        {"rt_path", tier::rtPathName(p.path)},
                        {"reason", p.reason}});
    }
    return list;
}

json deviceJson(const vk::PhysicalDeviceInfo& d) {
    json heaps = json::array();
    for (const auto& h : d.heaps) {
        heaps.push_back({{"size_mib", h.size / (1024 * 1024)}, {"device_local", h.device_local}});
    }
    return {
        {"index", d.index},
        {"name", d.name},
        {"type", vk::deviceTypeName(d.type)},
        {"vendor_id", d.vendor_id},
        {"vendor", vendorName(d.vendor_id)},
        {"device_id", d.device_id},
        {"driver_name", d.driver_name},
        {"driver_info", d.driver_info},
        {"driver_version", vk::driverVersionString(d.vendor_id, d.driver_version)},
        {"api_version", vk::versionString(d.api_version)},
        {"memory_heaps", heaps},
        {"max_image_dimension_2d", d.max_image_dimension_2d},
        {"features",
         {{"dynamic_rendering", d.dynamic_rendering},
          {"synchronization2", d.synchronization2},
          {"buffer_device_address", d.buffer_device_address},
          {"descriptor_indexing", d.descriptor_indexing},
          {"timestamps",
           {{"period_ns", d.timestamp_period_ns},
            {"compute_and_graphics", d.timestamp_compute_and_graphics},
            {"valid_bits", d.timestamp_valid_bits}}},
          {"acceleration_structure", d.acceleration_structure},
          {"ray_query", d.ray_query},
          {"ray_tracing_pipeline", d.ray_tracing_pipeline},
          {"invocation_reorder", d.invocation_reorder}}},
        {"tiers", tiers(d)},
    };
}

void printText(const json& caps) {
    std::printf("Vulkan loader %s%s\n", caps["loader_version"].get<std::string>().c_str(),
                caps["validation"].get<bool>() ? " (validation on)" : "");
    for (const auto& d : caps["devices"]) {
        const bool chosen = d["index"] == caps["chosen_device"];
        std::printf("%s device %d: %s (%s, %s)\n", chosen ? "*" : " ", d["index"].get<int>(),
                    d["name"].get<std::string>().c_str(), d["type"].get<std::string>().c_str(),
                    d["vendor"].get<std::string>().c_str());
        std::printf("    driver %s %s (%s), Vulkan %s, max image %u\n",
                    d["driver_name"].get<std::string>().c_str(),
                    d["driver_version"].get<std::string>().c_str(),
                    d["driver_info"].get<std::string>().c_str(),
                    d["api_version"].get<std::string>().c_str(),
                    d["max_image_dimension_2d"].get<uint32_t>());
        for (const auto& h : d["memory_heaps"]) {
            std::printf("    heap %llu MiB%s\n", h["size_mib"].get<unsigned long long>(),
                        h["device_local"].get<bool>() ? " device-local" : "");
        }
        const auto& f = d["features"];
        std::printf("    features:");
        for (auto it = f.begin(); it != f.end(); ++it) {
            if (it.value().is_boolean())
                std::printf(" %s=%s", it.key().c_str(), it.value().get<bool>() ? "yes" : "no");
        }
        std::printf("\n    timestamps: period %.3f ns, compute+graphics %s, %u valid bits\n",
                    f["timestamps"]["period_ns"].get<double>(),
                    f["timestamps"]["compute_and_graphics"].get<bool>() ? "yes" : "no",
                    f["timestamps"]["valid_bits"].get<uint32_t>());
        for (const auto& t : d["tiers"]) {
            std::printf("    tier %-10s %s: %s\n", t["tier"].get<std::string>().c_str(),
                        t["possible"].get<bool>() ? "possible" : "not possible",
                        t["reason"].get<std::string>().c_str());
        }
    }
    std::printf("chosen tier: %s (%s)\n", caps["chosen_tier"].get<std::string>().c_str(),
                caps["tier_reason"].get<std::string>().c_str());
    if (caps.contains("calibration")) {
        const auto& c = caps["calibration"];
        std::printf("calibration: %s (%s)\n", c["source"].get<std::string>().c_str(),
                    c["cache"].get<std::string>().c_str());
    }
    for (const auto& t : caps.value("tier_costs", json::array())) {
        std::printf(
            "    cost %-10s %.2f ms per view + %.2f ms per Mpix (1 view 640x360: %.2f ms, 4 "
            "views: %.2f ms)\n",
            t["tier"].get<std::string>().c_str(), t["per_view_ms"].get<double>(),
            t["per_mpix_ms"].get<double>(), t["ms_1_view_640x360"].get<double>(),
            t["ms_4_views_640x360"].get<double>());
    }
}

struct CapsOptions {
    bool help = false;
    bool as_json = false;
    vk::DeviceDesc device;
    std::optional<tier::Tier> forced;
    session::TierCalibrationDesc calibration;
    bool calibrate = true;      // --no-calibration: possible tiers only
    bool cached_score = false;  // --cached: the host score from the cache, never measured
    std::filesystem::path scene;
    tier::Workload work;
};

// The command line, checked; `help` alone is set when --help printed the usage.
Result<CapsOptions> parseCapsOptions(int argc, char** argv) {
    CapsOptions o;
    Args args("caps",
              "caps [--json] [--device N] [--validation] [--cached] [--tier NAME] [--calibrate]\n"
              "             [--no-calibration] [--views N] [--size WxH] [--cache-dir DIR]",
              "What this machine's Vulkan devices can do, the tiers possible on each, and the\n"
              "tier the policy picks from a calibration run (cached per device, driver, build).");
    bool recalibrate = false, no_calibration = false;
    std::optional<std::string> device_arg, size, tier_name, cache_dir, rt_path;
    std::string scene = session::defaultScenePath().string();
    uint32_t views = 1;
    args.flag("--json", o.as_json, "machine-readable (schema lantern.caps/2)");
    args.flag("--validation", o.device.validation, "Vulkan validation layers on");
    args.value("--device", device_arg, "N", "the device to choose (default: lantern's pick)");
    args.value("--tier", tier_name, "NAME",
               "force raster, rt-shadows, restir-di or restir-gi (refused when not possible)");
    args.flag("--calibrate", recalibrate, "measure again, ignoring the cache");
    args.flag("--no-calibration", no_calibration, "possible tiers only, no calibration run");
    args.number("--views", views, 1, LANTERN_MAX_VIEWS, "views the tier is decided for");
    args.value("--size", size, "WxH", "each view's size (default 640x360)");
    args.value("--cache-dir", cache_dir, "DIR", "calibration cache (default: user cache dir)");
    args.value("--scene", scene, "FILE", "the scene calibrated on");
    args.flag("--cached", o.cached_score, "show the cached host score, never measure one");
    args.value("--rt-path", rt_path, "auto|query|pipeline",
               "the ray path rt-shadows uses: the other one is treated as absent");
    auto parsed = args.parse(argc, argv, 2);
    if (!parsed) return makeError(parsed.error());
    if (*parsed) {
        o.help = true;
        return o;
    }
    o.device.quiet = true;
    if (rt_path) {
        auto path = vk::parseRayPathRequest(*rt_path);
        if (!path) return makeError(path.error());
        o.device.rt_path = *path;
    }
    o.calibration.use_cache = !recalibrate;
    o.calibrate = !no_calibration;
    o.calibration.progress = !o.as_json;
    if (cache_dir) o.calibration.cache_dir = *cache_dir;
    o.scene = scene;
    o.work.views = views;
    if (device_arg) {
        uint32_t index = 0;
        const std::string& text = *device_arg;
        auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
        if (ec != std::errc() || end != text.data() + text.size())
            return makeError("--device '" + text + "': not a whole number");
        o.device.device_index = static_cast<int>(index);
    }
    if (size) {
        auto wh = parseSize(*size, "--size");
        if (!wh) return makeError(wh.error());
        o.work.width = wh->width;
        o.work.height = wh->height;
    }
    if (tier_name) {
        o.forced = tier::tierFromName(*tier_name);
        if (!o.forced)
            return makeError("--tier '" + *tier_name +
                             "': expected raster, rt-shadows, restir-di or restir-gi");
    }
    return o;
}

// The chosen device's decision: calibrated (or cached) costs on the default scene, then
// the policy for the asked views. Writes chosen_tier, tier_reason, tier_costs.
Result<void> decideTier(const CapsOptions& o, json& caps) {
    session::RenderSessionDesc sd;
    sd.scene = o.scene;
    sd.device = o.device;
    // As a host would: rays where a tier that traces may be picked (on a CPU device only
    // when --tier rt-shadows asks).
    sd.device.ray_tracing = session::hostRayTracing(o.forced);
    sd.renderer.max_views = 2;
    sd.renderer.max_width = 640;
    sd.renderer.max_height = 360;
    auto session = session::RenderSession::create(sd);
    if (!session) return makeError("calibration: " + session.error());
    if (auto why = session::checkForcedTier(**session, o.forced); !why.empty())
        return makeError(why);
    auto outcome = session::calibrateTiers(**session, o.calibration);
    if (!outcome) return makeError(outcome.error());
    const auto caps_in = session::tierCapabilities((*session)->device().info());
    const auto costs = outcome->calibration.costs();
    tier::TierPolicy policy(caps_in, costs, o.forced);
    const json d = session::decisionJson(policy.decide(o.work), costs);
    for (auto it = d.begin(); it != d.end(); ++it) caps[it.key()] = it.value();
    caps["calibration"] = {{"source", outcome->source},
                           {"cache", outcome->cache_reason},
                           {"cache_file", outcome->cache_file.string()},
                           {"frames", outcome->calibration.frames}};
    caps["workload"] = {
        {"views", o.work.views}, {"width", o.work.width}, {"height", o.work.height}};
    return {};
}

json scoreJson(const session::HostScore& s) {
    return {{"score", s.score},
            {"source", s.source},
            {"reason", s.reason},
            {"frame_ms", s.frame_ms},
            {"tier", s.tier},
            {"key", s.key},
            {"cache_file", s.cache_file.string()},
            {"from", s.source.rfind("calibration", 0) == 0 ? "tier calibration" : "fixed workload"},
            {"workload",
             "the arena, 2 views at 640x360 (the calibration's costs predict it; the "
             "fixed workload: raster, median of 7 frames after 5)"}};
}

void printScore(const session::HostScore& s) {
    std::printf("host score %u (%s): %s\n", s.score, s.source.c_str(), s.reason.c_str());
    if (!s.cache_file.empty()) std::printf("    cached in %s\n", s.cache_file.c_str());
}

}  // namespace

int capsCommand(int argc, char** argv) {
    auto options = parseCapsOptions(argc, argv);
    if (!options) {
        std::fprintf(stderr, "lantern caps: %s\n", options.error().c_str());
        return 2;
    }
    if (options->help) return 0;
    const CapsOptions& o = *options;
    auto device = vk::Device::create(o.device);
    if (!device) {
        std::fprintf(stderr, "lantern caps: %s\n", device.error().c_str());
        // DESIGN §9: a machine without Vulkan can still play, as a thin peer.
        std::fprintf(stderr,
                     "lantern caps: host score 0: this machine cannot host; `lantern "
                     "play` joins as a thin peer\n");
        return 1;
    }
    session::HostScoreDesc score_desc;
    score_desc.content_dir = session::defaultScenePath().parent_path();
    score_desc.measure_if_missing = !o.cached_score;
    score_desc.device = o.device;
    // The device as `play` would host on it, so the score's calibration is the host's.
    score_desc.device.ray_tracing = session::hostRayTracing(o.forced);
    score_desc.calibrate = o.calibrate;  // --no-calibration: the fixed workload's score
    score_desc.cache_dir = o.calibration.cache_dir;
    device->reset();  // the score's workload makes its own device
    tuneMallocForSoftwareVulkan();
    const session::HostScore score = session::hostScore(score_desc);
    auto again = vk::Device::create(o.device);
    if (!again) {
        std::fprintf(stderr, "lantern caps: %s\n", again.error().c_str());
        return 1;
    }
    device = std::move(again);
    const auto& info = (*device)->instanceInfo();
    const auto caps_in = session::tierCapabilities((*device)->info());
    if (o.forced) {
        if (auto why = tier::TierPolicy::checkForced(caps_in, *o.forced); !why.empty()) {
            std::fprintf(stderr, "lantern caps: --tier %s: %s\n", tier::tierName(*o.forced),
                         why.c_str());
            return 2;
        }
    }
    json caps = {
        {"schema", "lantern.caps/2"},    {"loader_version", vk::versionString(info.loader_version)},
        {"validation", info.validation}, {"chosen_device", (*device)->info().index},
        {"chosen_tier", "raster"},       {"tier_reason", "not calibrated (--no-calibration)"}};
    caps["devices"] = json::array();
    for (const auto& d : info.devices) caps["devices"].push_back(deviceJson(d));
    caps["host_score"] = scoreJson(score);
    device->reset();  // the calibration makes its own
    if (o.calibrate) {
        if (auto r = decideTier(o, caps); !r) {
            std::fprintf(stderr, "lantern caps: %s\n", r.error().c_str());
            return 1;
        }
    }
    if (o.as_json) {
        std::cout << caps.dump(2) << "\n";
    } else {
        printText(caps);
        printScore(score);
    }
    return 0;
}

}  // namespace lantern::app
