// HostScore: how strong a host this machine is (DESIGN §7): the number beacons carry and
// the election compares, so "strongest" means what a fixed workload measured here, not
// what a device claims. Until the tier calibration lands (another issue), this file is
// the whole of it: replace measureHostScore()/quantiseScore() and keep the struct.
//
// Workload: the arena, 2 views at 640x360, raster, bots playing; the median host frame
// time of 7 frames after 5 warm-up frames (lavapipe compiles shaders on first use).
// Quantised to 8 steps per doubling of the frame rate, so run-to-run noise (a few %)
// rarely moves a machine a step, and frozen: measured once per device + driver + build
// and cached in the user's cache directory, so a start does not re-measure.
// No Vulkan loader or device → 0: never elected, joins as a thin peer.
//
// Contract: functions on the caller's (main) thread; measuring makes and destroys its own
// device. The cache is one small JSON file per key; an unreadable or foreign one is
// ignored (measured again and rewritten).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "vk/Device.h"

namespace lantern::session {

struct HostScore {
    uint32_t score = 0;     // 0: cannot host, never elected
    std::string source;     // "measured", "cache", "override", "unavailable"
    std::string reason;     // one line for people: what was measured, or why 0
    double frame_ms = 0.0;  // the workload's median host frame time (measured/cache)
    std::string tier = "raster";
    std::string device, driver;  // what it was measured on
    std::string key;             // device + driver + build, 16 hex digits
    std::filesystem::path cache_file;
};

struct HostScoreDesc {
    std::filesystem::path content_dir;  // scene.gltf and props.gltf (the arena)
    vk::DeviceDesc device;
    std::optional<uint32_t> override_score;  // --score-override: tests pick the winner
    bool measure_if_missing = true;          // false: 0 with "not measured yet" (caps --cached)
    std::filesystem::path cache_dir;         // empty: hostScoreCacheDir()
};

HostScore hostScore(const HostScoreDesc& desc);
// 8 steps per doubling of the workload's frame rate, raster tier: 1 + floor(8 log2(fps)),
// at least 1 for anything that rendered (20 ms → 46, 2.8 ms → 68).
uint32_t quantiseScore(double frame_ms);
// $XDG_CACHE_HOME/lantern, else $HOME/.cache/lantern, else ./.lantern-cache.
std::filesystem::path hostScoreCacheDir();

}  // namespace lantern::session
