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
#include "session/TierCalibration.h"
#include "tier/Calibration.h"

namespace lantern::session {

namespace {

constexpr const char* kSchema = "lantern.host_score/2";  // /2: 1 + 4 steps + rung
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

// The score's host: the arena with 2 bot players at 640x360, on the device as this
// machine would host (its ray path included, so the calibration is the host's).
Result<std::unique_ptr<GameHost>> scoreHost(const HostScoreDesc& desc) {
    GameHostDesc g;
    g.local_players = 2;
    g.max_view_width = 640;
    g.max_view_height = 360;
    g.bots = true;
    g.bot_seed = 1;
    g.content_dir = desc.content_dir;
    g.device = desc.device;
    g.device.quiet = true;
    return GameHost::create(g);
}

// The fallback's fixed workload: 2 views at 640x360 at raster on `host`.
Measured measureFixed(GameHost& host) {
    applyTier(host.session().renderer(), tier::Tier::Raster);
    const std::vector<ViewRect> rects = {{0, 0, 640, 360}, {640, 0, 640, 360}};
    std::vector<double> ms;
    auto last = std::chrono::steady_clock::now();
    for (uint32_t i = 0; i < kWarmupFrames + kMeasuredFrames; ++i) {
        host.frame(1.0 / 60.0, rects, nullptr, nullptr);
        const auto now = std::chrono::steady_clock::now();
        // Steady state: frame() returns once the slot two frames back is free, so the time
        // between returns is the host's frame time.
        if (i >= kWarmupFrames)
            ms.push_back(std::chrono::duration<double, std::milli>(now - last).count());
        last = now;
    }
    host.finish(nullptr);
    std::sort(ms.begin(), ms.end());
    return {true, ms[ms.size() / 2], {}};
}

// The score from a calibration (DESIGN §7); false if it cannot give one.
bool scoreOf(const vk::PhysicalDeviceInfo& info, const tier::Calibration& c, HostScore& s) {
    const tier::ScoreResult r = tier::scoreFromCalibration(tierCapabilities(info), c.costs());
    if (r.score == 0) return false;
    s.score = r.score;
    s.tier = tier::tierName(r.tier);
    s.frame_ms = r.frame_ms;
    s.reason = "tier calibration: " + r.reason;
    return true;
}

// A cached calibration of this device, driver, build and ray path that covers every tier
// it could draw (as calibrateTiers would take it).
std::optional<tier::Calibration> cachedCalibration(const std::filesystem::path& dir,
                                                   const vk::Device& device,
                                                   std::filesystem::path& file) {
    tier::CalibrationKey key = calibrationKey(device.info());
    key.build += std::string(" rays=") + vk::rayPathName(device.rayPath());
    const tier::CalibrationCache cache(dir);
    file = cache.file(key);
    tier::CacheLookup lookup = cache.load(key);
    if (!lookup.hit) return std::nullopt;
    const auto possible = tier::possibleTiers(tierCapabilities(device.info()));
    for (const auto& p : possible) {
        if (!p.possible || (p.tier != tier::Tier::Raster && device.rayPath() == vk::RayPath::None))
            continue;
        bool has = false;
        for (const auto& smp : lookup.hit->samples) has = has || smp.tier == p.tier;
        if (!has) return std::nullopt;
    }
    return lookup.hit;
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
    return tier::composeScore(tier::rateSteps(frame_ms), tier::Tier::Raster);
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
    const vk::PhysicalDeviceInfo info = (*device)->info();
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
    // The tier calibration first (the host's own, cached per device + driver + build + ray
    // path); the fixed workload only where there is none.
    std::filesystem::path calibration_file;
    if (auto c = cachedCalibration(dir, **device, calibration_file); c && scoreOf(info, *c, s)) {
        s.source = "calibration-cache";
        s.cache_file = calibration_file;
        return s;
    }
    device->reset();  // the workload makes its own device
    // The fixed workload's cached score where no calibration is to be made (a machine that
    // calibrates measures that rather than keep an older fallback).
    if ((!desc.calibrate || !desc.measure_if_missing) && readCache(s.cache_file, s.key, s)) {
        s.source = "cache";
        s.reason = "fixed workload, measured earlier on this device, driver and build";
        return s;
    }
    if (!desc.measure_if_missing) {
        s.source = "unavailable";
        s.reason = "not measured yet on this device, driver and build";
        return s;
    }
    auto host = scoreHost(desc);
    if (!host) {
        s.source = "unavailable";
        s.reason = "cannot host: " + host.error();
        return s;
    }
    if (desc.calibrate) {
        TierCalibrationDesc cd;
        cd.cache_dir = dir;
        if (auto c = calibrateTiers((*host)->session(), cd);
            c && scoreOf((*host)->session().device().info(), c->calibration, s)) {
            s.source = "calibration";
            s.cache_file = c->cache_file;
            return s;
        }
    }
    const Measured m = measureFixed(**host);
    s.frame_ms = m.frame_ms;
    s.score = quantiseScore(m.frame_ms);
    s.tier = "raster";
    s.source = "measured";
    char line[160];
    std::snprintf(line, sizeof line,
                  "fixed workload: arena, 2 views at 640x360, raster: median %.2f ms", m.frame_ms);
    s.reason = line;
    writeCache(s);
    return s;
}

}  // namespace lantern::session
