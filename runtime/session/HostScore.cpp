#include "session/HostScore.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "session/ChildProcess.h"
#include "session/GameHost.h"

namespace lantern::session {

namespace {

constexpr const char* kSchema = "lantern.host_score/1";
constexpr uint32_t kWarmupFrames = 5;
constexpr uint32_t kMeasuredFrames = 7;

uint64_t fnv1a(uint64_t h, const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    return (h ^ 0xff) * 0x100000001b3ull;  // a separator, so "ab"+"c" != "a"+"bc"
}

// This build: the program's size and modification time (a rebuilt program measures again).
std::string buildId() {
    struct stat st {};
    const std::string exe = selfProgram().string();
    if (stat(exe.c_str(), &st) != 0) return "unknown-build";
    return std::to_string(uint64_t(st.st_size)) + "@" + std::to_string(uint64_t(st.st_mtime));
}

std::string hex16(uint64_t v) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)v);
    return buf;
}

struct Measured {
    bool ok = false;
    double frame_ms = 0.0;
    std::string error;
};

// The fixed workload on an already-probed device description.
Measured measure(const HostScoreDesc& desc) {
    GameHostDesc g;
    g.local_players = 2;
    g.max_view_width = 640;
    g.max_view_height = 360;
    g.bots = true;
    g.bot_seed = 1;
    g.content_dir = desc.content_dir;
    g.device = desc.device;
    g.device.quiet = true;
    g.device.ray_tracing = vk::RayTracing::Off;  // a raster workload: no tier that traces runs here
    auto host = GameHost::create(g);
    if (!host) return {false, 0.0, host.error()};
    const std::vector<ViewRect> rects = {{0, 0, 640, 360}, {640, 0, 640, 360}};
    std::vector<double> ms;
    auto last = std::chrono::steady_clock::now();
    for (uint32_t i = 0; i < kWarmupFrames + kMeasuredFrames; ++i) {
        (*host)->frame(1.0 / 60.0, rects, nullptr, nullptr);
        const auto now = std::chrono::steady_clock::now();
        // Steady state: frame() returns once the slot two frames back is free, so the time
        // between returns is the host's frame time.
        if (i >= kWarmupFrames)
            ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
        last = now;
    }
    (*host)->finish(nullptr);
    std::sort(ms.begin(), ms.end());
    return {true, ms[ms.size() / 2], {}};
}

bool readCache(const std::filesystem::path& file, const std::string& key, HostScore& out) {
    std::ifstream in(file);
    if (!in) return false;
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_object() || j.value("schema", "") != kSchema || j.value("key", "") != key)
        return false;
    if (!j.contains("score") || !j["score"].is_number_unsigned()) return false;
    out.score = j["score"].get<uint32_t>();
    out.frame_ms = j.value("frame_ms", 0.0);
    out.tier = j.value("tier", "raster");
    return out.score > 0;
}

void writeCache(const HostScore& s) {
    std::error_code ec;
    std::filesystem::create_directories(s.cache_file.parent_path(), ec);
    const nlohmann::json j = {{"schema", kSchema},
                              {"key", s.key},
                              {"score", s.score},
                              {"frame_ms", s.frame_ms},
                              {"tier", s.tier},
                              {"device", s.device},
                              {"driver", s.driver},
                              {"views", 2},
                              {"width", 640},
                              {"height", 360},
                              {"frames", kMeasuredFrames}};
    const auto tmp = s.cache_file.string() + ".tmp";
    {
        std::ofstream out(tmp);
        if (!out) return;  // a read-only home: measured again next time, nothing breaks
        out << j.dump(2) << "\n";
    }
    std::filesystem::rename(tmp, s.cache_file, ec);
}

}  // namespace

uint32_t quantiseScore(double frame_ms) {
    if (!(frame_ms > 0.0) || !std::isfinite(frame_ms)) return 0;
    const double fps = 1000.0 / frame_ms;
    const double steps = std::floor(8.0 * std::log2(std::max(fps, 1.0)));
    return uint32_t(std::clamp(steps, 0.0, 998.0)) + 1;
}

std::filesystem::path hostScoreCacheDir() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
        return std::filesystem::path(x) / "lantern";
    if (const char* h = std::getenv("HOME"); h && *h)
        return std::filesystem::path(h) / ".cache" / "lantern";
    return std::filesystem::path(".lantern-cache");
}

HostScore hostScore(const HostScoreDesc& desc) {
    HostScore s;
    if (desc.override_score) {
        s.score = *desc.override_score;
        s.source = "override";
        s.reason =
            "--score-override " + std::to_string(s.score) + " (a test setting, not measured)";
        return s;
    }
    vk::DeviceDesc probe = desc.device;
    probe.quiet = true;
    auto device = vk::Device::create(probe);
    if (!device) {
        s.source = "unavailable";
        s.reason = "cannot host: " + device.error();
        return s;
    }
    const vk::PhysicalDeviceInfo& info = (*device)->info();
    s.device = info.name;
    s.driver = info.driver_name + " " + info.driver_info;
    uint64_t h = 0xcbf29ce484222325ull;
    for (const std::string& part :
         {info.name, std::to_string(info.vendor_id), std::to_string(info.device_id),
          std::to_string(info.driver_version), info.driver_info, buildId()})
        h = fnv1a(h, part);
    s.key = hex16(h);
    const auto dir = desc.cache_dir.empty() ? hostScoreCacheDir() : desc.cache_dir;
    s.cache_file = dir / ("host-score-" + s.key + ".json");
    device->reset();  // the workload makes its own device
    if (readCache(s.cache_file, s.key, s)) {
        s.source = "cache";
        s.reason = "measured earlier on this device, driver and build";
        return s;
    }
    if (!desc.measure_if_missing) {
        s.source = "unavailable";
        s.reason = "not measured yet on this device, driver and build";
        return s;
    }
    const Measured m = measure(desc);
    if (!m.ok) {
        s.source = "unavailable";
        s.reason = "cannot host: " + m.error;
        return s;
    }
    s.frame_ms = m.frame_ms;
    s.score = quantiseScore(m.frame_ms);
    s.source = "measured";
    char line[160];
    std::snprintf(line, sizeof line, "arena, 2 views at 640x360, raster: median %.2f ms",
                  m.frame_ms);
    s.reason = line;
    writeCache(s);
    return s;
}

}  // namespace lantern::session
