// `lantern caps`: the devices, their tier-deciding features, and the possible tiers.
#include <charconv>
#include <cstdio>
#include <iostream>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/Args.h"
#include "app/Commands.h"
#include "session/HostScore.h"
#include "session/RenderSession.h"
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

// DESIGN §7: features make a tier possible; the calibration run decides what is
// affordable. Until it lands the host renders raster.
json tiers(const vk::PhysicalDeviceInfo& d) {
    const std::string raster = d.rasterBlocker();
    std::string rt;
    if (!raster.empty())
        rt = "raster is not possible: " + raster;
    else if (!d.acceleration_structure)
        rt = "no VK_KHR_acceleration_structure";
    else if (!d.ray_query && !d.ray_tracing_pipeline)
        rt = "neither ray queries nor an RT pipeline";
    json list = json::array();
    auto add = [&](const char* name, const std::string& blocker, const char* ok_reason) {
        list.push_back({{"tier", name},
                        {"possible", blocker.empty()},
                        {"reason", blocker.empty() ? ok_reason : blocker}});
    };
    add("raster", raster,
        "Vulkan 1.3 with dynamic rendering, synchronization2, descriptor indexing");
    add("rt-shadows", rt,
        d.ray_query ? "acceleration structures + ray query"
                    : "acceleration structures + RT pipeline");
    add("restir-di", rt, "as rt-shadows");
    add("restir-gi", rt, "as rt-shadows");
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
}

json scoreJson(const session::HostScore& s) {
    return {{"score", s.score},
            {"source", s.source},
            {"reason", s.reason},
            {"frame_ms", s.frame_ms},
            {"tier", s.tier},
            {"key", s.key},
            {"cache_file", s.cache_file.string()},
            {"workload", "the arena, 2 views at 640x360, raster, median of 7 frames after 5"}};
}

void printScore(const session::HostScore& s) {
    std::printf("host score %u (%s): %s\n", s.score, s.source.c_str(), s.reason.c_str());
    if (!s.cache_file.empty()) std::printf("    cached in %s\n", s.cache_file.c_str());
}

}  // namespace

int capsCommand(int argc, char** argv) {
    Args args("caps", "caps [--json] [--device N] [--validation] [--cached]",
              "What this machine's Vulkan devices can do, the tier lantern would choose, and\n"
              "its host score for the election (measured once, then cached).");
    bool as_json = false, cached_only = false;
    vk::DeviceDesc desc;
    desc.quiet = true;
    std::optional<std::string> device_arg;
    args.flag("--json", as_json, "machine-readable (schema lantern.caps/1)");
    args.flag("--validation", desc.validation, "Vulkan validation layers on");
    args.value("--device", device_arg, "N", "the device to choose (default: lantern's pick)");
    args.flag("--cached", cached_only, "show the cached host score, never measure one");
    auto parsed = args.parse(argc, argv, 2);
    if (parsed && *parsed) return 0;
    uint32_t index = 0;
    if (parsed && device_arg) {
        const std::string& text = *device_arg;
        auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
        if (ec != std::errc() || end != text.data() + text.size())
            parsed = makeError("--device '" + text + "': not a whole number");
    }
    if (!parsed) {
        std::fprintf(stderr, "lantern caps: %s\n", parsed.error().c_str());
        return 2;
    }
    desc.device_index = device_arg ? static_cast<int>(index) : -1;
    auto device = vk::Device::create(desc);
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
    score_desc.measure_if_missing = !cached_only;
    score_desc.device = desc;
    device->reset();  // the score's workload makes its own device
    tuneMallocForSoftwareVulkan();
    const session::HostScore score = session::hostScore(score_desc);
    auto again = vk::Device::create(desc);
    if (!again) {
        std::fprintf(stderr, "lantern caps: %s\n", again.error().c_str());
        return 1;
    }
    device = std::move(again);
    const auto& info = (*device)->instanceInfo();
    json caps = {{"schema", "lantern.caps/1"},
                 {"loader_version", vk::versionString(info.loader_version)},
                 {"validation", info.validation},
                 {"chosen_device", (*device)->info().index},
                 {"chosen_tier", "raster"},
                 {"tier_reason",
                  "the calibration run that picks an affordable tier arrives with the tier work; "
                  "until then every host renders raster"}};
    caps["devices"] = json::array();
    for (const auto& d : info.devices) caps["devices"].push_back(deviceJson(d));
    caps["host_score"] = scoreJson(score);
    if (as_json) {
        std::cout << caps.dump(2) << "\n";
    } else {
        printText(caps);
        printScore(score);
    }
    return 0;
}

}  // namespace lantern::app
