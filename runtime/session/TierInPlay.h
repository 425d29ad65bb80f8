// TierInPlay: the host's tier and per-view scale during play (DESIGN §7). Chosen at start
// from the calibration (or its cache), then predicted again from the same measured costs
// whenever the views the host renders change — a peer joins or leaves, a view is resized,
// the streaming controller changes a scale — with the policy's hysteresis, and no
// calibration frames mid-game. Over budget the per-view scale drops first, then the tier.
// A tier forced by --tier is kept and drawn at full scale (the user asked for that tier;
// its cost is theirs to judge); a host without calibration (--no-calibration) keeps raster
// at full scale. Every change is printed and recorded (the `tier` telemetry record).
//
// Contract: the host's main thread only. Borrows nothing past a call.
#pragma once

#include <optional>
#include <string>

#include "core/Result.h"
#include "session/TierCalibration.h"
#include "telemetry/TelemetrySink.h"
#include "tier/TierPolicy.h"

namespace lantern::session {

class GameHost;

struct TierInPlayDesc {
    bool calibrate = true;                          // false: --no-calibration
    std::optional<tier::Tier> forced;               // --tier NAME
    const TierCalibrationOutcome* known = nullptr;  // calibrated ahead (play's WarmHost)
};

class TierInPlay {
public:
    // Calibrates (or reads the cache) and applies the first decision, for one full-size
    // view. An error names why a forced tier can't be drawn.
    static Result<TierInPlay> choose(GameHost& game, const TierInPlayDesc& desc);

    // The views the host renders now, at their full size (`work.stream_scale`: the smallest
    // scale the streaming controller asks of any link). Re-decides; a change of tier or
    // scale is applied to the renderer, printed and recorded in `sink` (if any). Returns
    // the per-view scale the policy asks for (1 when forced or not calibrated).
    double update(GameHost& game, const tier::Workload& work, telemetry::TelemetrySink* sink);

    double scale() const { return m_scale; }
    const tier::Decision& decision() const { return m_decision; }
    // The `tier` record of the current decision.
    void record(telemetry::TelemetrySink& sink) const;

private:
    std::optional<tier::TierPolicy> m_policy;  // empty: not calibrated, or forced
    tier::Decision m_decision;
    std::string m_source = "none";                    // "measured", "cache", "none"
    double m_raster_ms = 0.0, m_rt_shadows_ms = 0.0;  // calibrated, 1 view of 640x360
    double m_scale = 1.0;
    std::string m_workload;  // "2 views of 480x270" of the last decision
};

}  // namespace lantern::session
