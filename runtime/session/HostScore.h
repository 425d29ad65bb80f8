// HostScore: how strong a host this machine is (DESIGN §7): the number beacons carry and
// the election compares, so "strongest" means what was measured here, not what a device
// claims.
//
// From the tier calibration (session/TierCalibration, the host's own: the arena on the
// device as this machine hosts, its ray path included) where one exists or can be made:
// tier::scoreFromCalibration, headroom first (8 steps per doubling of the frame rate of 2
// views at 640x360 at raster), the best tier affordable there second. Read from the
// calibration cache when it holds this device + driver + build + ray path, else measured
// (and cached, so the host that this machine may become reads it back). The fallback, where
// no calibration can be made: the fixed workload (2 views at 640x360, raster, bots, median of
// 7 frames after 5), on the same scale (quantiseScore), cached in its own file.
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
    uint32_t score = 0;  // 0: cannot host, never elected
    // "calibration", "calibration-cache" (tier calibration); "measured", "cache" (the fixed
    // workload's fallback); "override"; "unavailable".
    std::string source;
    std::string reason;                // one line for people: what was measured, or why 0
    double frame_ms = 0.0;             // 2 views of 640x360 at raster, ms (the headroom)
    std::string tier = "raster";       // the best tier affordable on that workload
    std::string device, driver;        // what it was measured on
    std::string key;                   // device + driver + build, 16 hex digits
    std::filesystem::path cache_file;  // the calibration's, or the fixed workload's
};

struct HostScoreDesc {
    std::filesystem::path content_dir;  // scene.gltf and props.gltf (the arena)
    vk::DeviceDesc device;
    std::optional<uint32_t> override_score;  // --score-override: tests pick the winner
    bool measure_if_missing = true;          // false: 0 with "not measured yet" (caps --cached)
    bool calibrate = true;  // false: no calibration is measured (a cached one is still read)
    std::filesystem::path cache_dir;  // empty: hostScoreCacheDir()
};

HostScore hostScore(const HostScoreDesc& desc);
// The raster-only score of a frame time, on tier::scoreFromCalibration's scale:
// 1 + 4 floor(8 log2 fps), at least 1 for anything that rendered (20 ms → 181, 2.8 ms → 269).
uint32_t quantiseScore(double frame_ms);
// $XDG_CACHE_HOME/lantern, else $HOME/.cache/lantern, else ./.lantern-cache.
std::filesystem::path hostScoreCacheDir();

}  // namespace lantern::session
