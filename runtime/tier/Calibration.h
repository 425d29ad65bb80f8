// Calibration: the measured cost of each possible tier on this device (DESIGN §7), its
// cache, and the host score made from it. Pure of Vulkan: app/TierCalibration renders
// the frames and hands the medians here.
//
// The cache is one JSON file per device (vendor, device id, name) in the user's cache
// directory ($XDG_CACHE_HOME/lantern, else ~/.cache/lantern). It holds the driver and
// the build it was measured with; a different driver or build makes it stale (the
// lookup says which changed) and the host measures again. A file that does not parse
// or names another schema is a miss, never an error: it is measured and rewritten.
//
// Contract: value types and free functions, any thread; CalibrationCache touches only
// its own directory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/Result.h"
#include "tier/TierPolicy.h"

namespace lantern::tier {

struct CalibrationKey {
    std::string device;  // the device's name
    uint32_t vendor_id = 0, device_id = 0;
    std::string driver;  // driver name + version + info
    std::string build;   // this program's build (app/ passes size@mtime of the binary)
};

struct Calibration {
    CalibrationKey key;
    uint32_t frames = 0;  // frames behind each median
    std::vector<CostSample> samples;

    std::vector<TierCost> costs() const;  // fitted per tier that has samples
};

struct CacheLookup {
    std::optional<Calibration> hit;
    std::string reason;  // "cached in FILE", "no cache file FILE", "driver changed: A -> B", ...
};

class CalibrationCache {
public:
    explicit CalibrationCache(std::filesystem::path dir);
    std::filesystem::path file(const CalibrationKey& key) const;
    CacheLookup load(const CalibrationKey& key) const;
    // Written through a temporary and renamed, so a reader never sees half a file.
    Result<void> store(const Calibration& calibration) const;

private:
    std::filesystem::path m_dir;
};

// $XDG_CACHE_HOME/lantern, else $HOME/.cache/lantern, else ./.lantern-cache.
std::filesystem::path defaultCacheDir();

// The election score (DESIGN §7) from a calibration, on the fixed workload (2 views at
// 640x360, full scale): the best tier affordable there ranks first (128 per rung), the
// headroom at it second, as 8 steps per doubling of the frame rate (1 + floor(8 log2
// fps), at most 127; at raster this is session/HostScore's quantiseScore). Nothing
// affordable: raster's steps. 0: cannot host. Noise of a few % rarely moves a step.
struct ScoreResult {
    uint32_t score = 0;
    Tier tier = Tier::Raster;
    double frame_ms = 0.0;  // predicted for the fixed workload at `tier`
    std::string reason;
};
ScoreResult scoreFromCalibration(const Capabilities& caps, const std::vector<TierCost>& costs);

}  // namespace lantern::tier
