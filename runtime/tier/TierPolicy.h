// TierPolicy: which rung of the tier ladder (DESIGN §7) the host renders, at which
// per-view scale, and why. Pure: no Vulkan, no clock, no files. Input is plain
// capability data (what the device has) and measured costs (what each tier took in the
// calibration run); output is a decision with the reasons a person reads in `lantern
// caps` and in the `tier` telemetry record.
//
// Features decide what is *possible*; measured costs decide what is *affordable* at
// the device kind's target rate (60 fps GPU, 30 fps CPU). Over budget the policy lowers
// the per-view scale first, then the tier; the floor is raster at the smallest scale,
// taken (and said) when nothing fits. Hysteresis: a better rung than the current one
// must fit with kUpgradeMargin to spare, the current rung stays while it fits, so
// predictions near a threshold do not flap.
//
// Contract: value types and free functions; TierPolicy keeps the current decision and
// is used by one thread (the host's main thread).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lantern::tier {

enum class Tier : uint8_t { Raster = 0, RtShadows = 1, RestirDi = 2, RestirGi = 3 };
constexpr uint32_t kTierCount = 4;
constexpr std::array<Tier, kTierCount> kAllTiers = {Tier::Raster, Tier::RtShadows, Tier::RestirDi,
                                                    Tier::RestirGi};

const char* tierName(Tier tier);
// "raster", "rt-shadows", "restir-di", "restir-gi"; nullopt for anything else.
std::optional<Tier> tierFromName(std::string_view name);

enum class DeviceKind : uint8_t { Gpu, Cpu };
// How an RT tier traces its rays on this device.
enum class RtPath : uint8_t { None, RayQuery, Pipeline };
const char* rtPathName(RtPath path);

// What the device has, copied from vk::PhysicalDeviceInfo by the caller (app/).
struct Capabilities {
    std::string device_name;
    DeviceKind kind = DeviceKind::Gpu;
    bool vulkan_1_3 = false;
    bool dynamic_rendering = false;
    bool synchronization2 = false;
    bool descriptor_indexing = false;
    bool buffer_device_address = false;
    bool acceleration_structure = false;
    bool ray_query = false;
    bool ray_tracing_pipeline = false;
    // Tiers this build's renderer draws (rt-shadows, restir-di and restir-gi by either ray
    // path: ray query or RT pipeline).
    std::array<bool, kTierCount> implemented = {true, true, true, true};
};

struct Possibility {
    Tier tier = Tier::Raster;
    bool possible = false;
    RtPath path = RtPath::None;
    std::string reason;  // why possible (what it uses) or why not
};

// One entry per tier, raster first.
std::vector<Possibility> possibleTiers(const Capabilities& caps);
// The ray path an RT tier uses: ray query where the device has it, else the pipeline.
RtPath rtPathFor(const Capabilities& caps);

// A tier's measured cost, fitted from calibration frames: host frame time =
// per_view_ms * views + per_mpix_ms * (pixels of all views / 1e6).
struct TierCost {
    Tier tier = Tier::Raster;
    double per_view_ms = 0.0;
    double per_mpix_ms = 0.0;
    double predict(uint32_t views, double total_mpix) const {
        return per_view_ms * views + per_mpix_ms * total_mpix;
    }
};

// One calibration measurement: the median host frame time of `views` views of
// width x height each.
struct CostSample {
    Tier tier = Tier::Raster;
    uint32_t views = 1;
    uint32_t width = 0, height = 0;
    double median_ms = 0.0;
};
// Least-squares fit of the two coefficients (clamped non-negative) from the samples
// of one tier; a single sample is all per-megapixel cost.
TierCost fitCost(Tier tier, const std::vector<CostSample>& samples);

// Per-view scales tried, best first (the streaming controller's ladder is the same
// shape: full, three quarters, half, ...).
constexpr std::array<double, 4> kScales = {1.0, 0.75, 0.5, 0.375};
constexpr double kUpgradeMargin = 0.85;  // a better rung must fit in 85 % of the budget

double targetFps(DeviceKind kind);  // 60 GPU, 30 CPU

struct Workload {
    uint32_t views = 1;
    uint32_t width = 640, height = 360;  // each view's full-scale size
    // The streaming controller's (AdaptiveQuality) scale; 1 = no wish. The smaller of
    // this and the policy's scale wins, and both reasons are kept.
    double stream_scale = 1.0;
    std::string stream_reason;
};

struct Decision {
    Tier tier = Tier::Raster;
    RtPath path = RtPath::None;
    double scale = 1.0;         // the applied per-view scale (min of policy and stream)
    double policy_scale = 1.0;  // what the cost model alone asked for
    double predicted_ms = 0.0;  // at tier and policy_scale
    double budget_ms = 0.0;
    bool forced = false;
    bool floor = false;    // nothing fitted: raster at the smallest scale
    bool can_host = true;  // false: not even raster is possible here
    std::vector<std::string> reasons;
    std::string reasonLine() const;  // the reasons joined with "; "
};

class TierPolicy {
public:
    // `costs`: one per tier that was calibrated; a possible tier without a cost is not
    // affordable (it was never measured). `forced`: --tier; check with checkForced().
    TierPolicy(Capabilities caps, std::vector<TierCost> costs, std::optional<Tier> forced = {});

    // Empty when `tier` may be forced on this device, else why not ("rt-shadows is not
    // possible on llvmpipe: no VK_KHR_acceleration_structure").
    static std::string checkForced(const Capabilities& caps, Tier tier);

    // The decision for these views; remembers it for the next call's hysteresis.
    Decision decide(const Workload& work);
    const std::optional<Decision>& current() const { return m_current; }
    const std::vector<Possibility>& possibilities() const { return m_possible; }
    const TierCost* cost(Tier tier) const;
    // Replace one tier's cost (the host refreshes the current tier's from measured play
    // frames; no calibration frames mid-game).
    void setCost(const TierCost& cost);

private:
    struct Rung {
        Tier tier;
        uint32_t scale_index;
    };
    double predict(const Rung& r, const Workload& w) const;
    bool better(const Rung& a, const Rung& b) const;
    Decision make(const Rung& r, const Workload& w, double budget) const;
    // The best rung of tier `t` that fits, with its reason; nullopt (and why) if none.
    std::optional<Decision> tryTier(Tier t, const Workload& work, double budget,
                                    std::vector<std::string>& reasons) const;
    static void applyStreamScale(Decision& d, const Workload& work);

    Capabilities m_caps;
    std::vector<TierCost> m_costs;
    std::optional<Tier> m_forced;
    std::vector<Possibility> m_possible;
    std::optional<Decision> m_current;
    std::optional<Rung> m_current_rung;
};

}  // namespace lantern::tier
