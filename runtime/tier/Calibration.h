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

// The election score (DESIGN §7) on the fixed workload (2 views at 640x360, full scale):
// headroom first, tier second. 1 + 4 × the rate steps (8 per doubling of the frame rate at
// raster, floor(8 log2 fps), at most kMaxRateSteps) + the best affordable rung (0 raster ..
// 3). A step is 9 % of frame rate, so run-to-run noise rarely moves one; the rung only
// orders machines of the same step (an RT GPU before a raster-only one as fast), never a
// slower machine before a faster one: a CPU device that affords rt-shadows at 30 ms stays
// below a GPU at raster in 2 ms. The headroom is measured at raster because every machine
// has it: "the headroom at the best tier" would rank a machine lower for affording rays.
constexpr uint32_t kRungsPerStep = 4;
constexpr uint32_t kMaxRateSteps = 249;  // scores stay within 1 + 4 × 249 + 3 = 1000
uint32_t rateSteps(double frame_ms);     // 0 for nothing measured
uint32_t composeScore(uint32_t rate_steps, Tier best);
struct ScoreResult {
    uint32_t score = 0;  // 0: cannot host
    Tier tier = Tier::Raster;
    double frame_ms = 0.0;  // predicted for the fixed workload at raster (the headroom)
    double tier_ms = 0.0;   // predicted for the fixed workload at `tier`
    std::string reason;
};
ScoreResult scoreFromCalibration(const Capabilities& caps, const std::vector<TierCost>& costs);

}  // namespace lantern::tier
