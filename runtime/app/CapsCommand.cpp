// `lantern caps`: the devices, their tier-deciding features, and the possible tiers.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "app/Args.h"
#include "app/Commands.h"
#include "app/RenderOptions.h"
#include "app/TierCalibration.h"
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
    for (const auto& p : tier::possibleTiers(tierCapabilities(d))) {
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
    bool as_json = false;
    vk::DeviceDesc device;
    std::optional<tier::Tier> forced;
    TierCalibrationDesc calibration;
    bool calibrate = true;  // --no-calibration: possible tiers only
    std::filesystem::path scene;
    tier::Workload work;
};

Result<CapsOptions> parseCapsOptions(Args& args) {
    CapsOptions o;
    o.as_json = args.flag("--json");
    o.device.validation = args.flag("--validation");
    o.device.quiet = true;
    o.calibration.use_cache = !args.flag("--calibrate");
    o.calibrate = !args.flag("--no-calibration");
    o.calibration.progress = !o.as_json;
    if (auto dir = args.value("--cache-dir")) o.calibration.cache_dir = *dir;
    o.scene = args.value("--scene").value_or(defaultScenePath().string());
    auto index = args.number("--device", UINT32_MAX, 0, UINT32_MAX);
    auto views = args.number("--views", 1, 1, LANTERN_MAX_VIEWS);
    if (!index) return makeError(index.error());
    if (!views) return makeError(views.error());
    o.device.device_index = *index == UINT32_MAX ? -1 : static_cast<int>(*index);
    o.work.views = *views;
    if (auto size = args.value("--size")) {
        auto parsed = parseSize(*size, "--size");
        if (!parsed) return makeError(parsed.error());
        o.work.width = parsed->width;
        o.work.height = parsed->height;
    }
    if (auto name = args.value("--tier")) {
        o.forced = tier::tierFromName(*name);
        if (!o.forced)
            return makeError("--tier '" + *name +
                             "': expected raster, rt-shadows, restir-di or restir-gi");
    }
    if (auto done = args.finish(); !done) return makeError(done.error());
    return o;
}

// The chosen device's decision: calibrated (or cached) costs on the default scene, then
// the policy for the asked views. Writes chosen_tier, tier_reason, tier_costs.
Result<void> decideTier(const CapsOptions& o, json& caps) {
    RenderSessionDesc sd;
    sd.scene = o.scene;
    sd.device = o.device;
    sd.renderer.max_views = 2;
    sd.renderer.max_width = 640;
    sd.renderer.max_height = 360;
    auto session = RenderSession::create(sd);
    if (!session) return makeError("calibration: " + session.error());
    auto outcome = calibrateTiers(**session, o.calibration);
    if (!outcome) return makeError(outcome.error());
    const auto caps_in = tierCapabilities((*session)->device().info());
    const auto costs = outcome->calibration.costs();
    tier::TierPolicy policy(caps_in, costs, o.forced);
    const json d = decisionJson(policy.decide(o.work), costs);
    for (auto it = d.begin(); it != d.end(); ++it) caps[it.key()] = it.value();
    caps["calibration"] = {{"source", outcome->source},
                           {"cache", outcome->cache_reason},
                           {"cache_file", outcome->cache_file.string()},
                           {"frames", outcome->calibration.frames}};
    caps["workload"] = {
        {"views", o.work.views}, {"width", o.work.width}, {"height", o.work.height}};
    return {};
}

}  // namespace

int capsCommand(int argc, char** argv) {
    Args args(argc, argv, 2);
    auto options = parseCapsOptions(args);
    if (!options) {
        std::fprintf(stderr, "lantern caps: %s\n", options.error().c_str());
        return 2;
    }
    const CapsOptions& o = *options;
    auto device = vk::Device::create(o.device);
    if (!device) {
        std::fprintf(stderr, "lantern caps: %s\n", device.error().c_str());
        return 1;
    }
    const auto& info = (*device)->instanceInfo();
    const auto caps_in = tierCapabilities((*device)->info());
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
    device->reset();  // the calibration makes its own
    if (o.calibrate) {
        if (auto r = decideTier(o, caps); !r) {
            std::fprintf(stderr, "lantern caps: %s\n", r.error().c_str());
            return 1;
        }
    }
    if (o.as_json)
        std::cout << caps.dump(2) << "\n";
    else
        printText(caps);
    return 0;
}

}  // namespace lantern::app
