// TierCalibration: the calibration run of DESIGN §7 on a host's own RenderSession —
// for each tier this device and build can draw, the real scene after shader warm-up,
// the median host frame time of >= 5 frames at two shapes after warm-up frames of both (1 view of
// 640x360, 2 views of 320x180, so per-view and per-megapixel costs separate), with a progress line
// on stderr; cached per device + driver + build (tier/Calibration) so a start does not measure
// again. Also the one mapping vk::PhysicalDeviceInfo → tier::Capabilities.
//
// Contract: main/render thread, on a session nobody else renders with meanwhile;
// the renderer is flushed before and after.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "core/Result.h"
#include "session/RenderSession.h"
#include "tier/Calibration.h"
#include "tier/TierPolicy.h"
#include "vk/Device.h"
#include "vk/PhysicalDeviceInfo.h"

namespace lantern::session {

tier::Capabilities tierCapabilities(const vk::PhysicalDeviceInfo& info);
// The ray path a host's device is created with (`host`, `play` and `caps` alike): rays only
// where a tier that traces may be chosen — none for --tier raster or a host that does not
// calibrate, on any device (lavapipe too) for --tier rt-shadows, else on a GPU only (features
// alone never put a CPU device in an RT tier, DESIGN §7).
vk::RayTracing hostRayTracing(std::optional<tier::Tier> forced, bool calibrate = true);
// Switches the renderer to draw `tier` (rt-shadows where the renderer has it, else raster).
void applyTier(render::Renderer& renderer, tier::Tier tier);
// The device, its driver (name, version, info) and this build (the program's size and
// modification time: a rebuilt program measures again).
tier::CalibrationKey calibrationKey(const vk::PhysicalDeviceInfo& info);

struct TierCalibrationDesc {
    std::filesystem::path cache_dir;  // empty: tier::defaultCacheDir()
    bool use_cache = true;            // false: measure, and rewrite the cache
    bool progress = true;             // "calibrating rt-shadows 2/4 ..." on stderr
    uint32_t warmup = 4;              // frames per shape before measuring (shader compile), twice
    uint32_t frames = 5;              // measured frames per shape; the median counts
};

struct TierCalibrationOutcome {
    tier::Calibration calibration;
    std::string source;  // "measured" or "cache"
    std::string cache_reason;
    std::filesystem::path cache_file;
};

Result<TierCalibrationOutcome> calibrateTiers(RenderSession& session,
                                              const TierCalibrationDesc& desc);

// What a host starts with: the calibration (measured or cached) and the policy's first
// decision for `work`, its reason line printed once on stderr; the renderer is switched
// to the decided tier.
struct HostTier {
    TierCalibrationOutcome calibration;
    std::vector<tier::TierCost> costs;
    tier::Decision decision;
};
// Empty when `forced` (if any) can be drawn by this session, else the message for --tier.
std::string checkForcedTier(RenderSession& session, std::optional<tier::Tier> forced);
// `known`: a calibration of this session made earlier (not measured again).
Result<HostTier> startHostTier(RenderSession& session, const TierCalibrationDesc& desc,
                               std::optional<tier::Tier> forced, const tier::Workload& work,
                               const TierCalibrationOutcome* known = nullptr);

// `lantern caps`' and the `tier` record's view of a decision: chosen_tier, tier_reason
// (with the measured cost), per-tier costs.
nlohmann::json decisionJson(const tier::Decision& decision,
                            const std::vector<tier::TierCost>& costs);

}  // namespace lantern::session
