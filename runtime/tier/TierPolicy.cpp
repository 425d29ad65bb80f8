#include "tier/TierPolicy.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace lantern::tier {

namespace {

std::string fmt(const char* format, double a) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, a);
    return buf;
}

std::string ms(double v) {
    return fmt("%.1f ms", v);
}

std::string viewsText(const Workload& w, double scale) {
    const auto sw = uint32_t(std::lround(w.width * scale));
    const auto sh = uint32_t(std::lround(w.height * scale));
    return std::to_string(w.views) + (w.views == 1 ? " view" : " views") + " at " +
           std::to_string(sw) + "x" + std::to_string(sh);
}

// Empty when raster can run, else why not.
std::string rasterBlocker(const Capabilities& c) {
    if (!c.vulkan_1_3) return "no Vulkan 1.3";
    if (!c.dynamic_rendering) return "no dynamic rendering";
    if (!c.synchronization2) return "no synchronization2";
    if (!c.descriptor_indexing) return "no descriptor indexing (bindless textures)";
    return {};
}

std::string rtBlocker(const Capabilities& c) {
    if (!c.acceleration_structure) return "no VK_KHR_acceleration_structure";
    if (!c.buffer_device_address) return "no bufferDeviceAddress";
    if (!c.ray_query && !c.ray_tracing_pipeline) return "neither ray query nor an RT pipeline";
    return {};
}

}  // namespace

const char* tierName(Tier tier) {
    switch (tier) {
        case Tier::Raster:
            return "raster";
        case Tier::RtShadows:
            return "rt-shadows";
        case Tier::RestirDi:
            return "restir-di";
        case Tier::RestirGi:
            return "restir-gi";
    }
    return "raster";
}

std::optional<Tier> tierFromName(std::string_view name) {
    for (Tier t : kAllTiers)
        if (name == tierName(t)) return t;
    return std::nullopt;
}

const char* rtPathName(RtPath path) {
    switch (path) {
        case RtPath::None:
            return "none";
        case RtPath::RayQuery:
            return "ray-query";
        case RtPath::Pipeline:
            return "rt-pipeline";
    }
    return "none";
}

RtPath rtPathFor(const Capabilities& caps) {
    if (!rtBlocker(caps).empty()) return RtPath::None;
    return caps.ray_query ? RtPath::RayQuery : RtPath::Pipeline;
}

std::vector<Possibility> possibleTiers(const Capabilities& caps) {
    std::vector<Possibility> out;
    const std::string raster = rasterBlocker(caps);
    const std::string rt = rtBlocker(caps);
    for (Tier t : kAllTiers) {
        Possibility p{t, false, RtPath::None, {}};
        if (!raster.empty()) {
            p.reason = t == Tier::Raster ? raster : "raster is not possible: " + raster;
        } else if (t == Tier::Raster) {
            p.possible = true;
            p.reason = "Vulkan 1.3 with dynamic rendering, synchronization2, descriptor indexing";
        } else if (!rt.empty()) {
            p.reason = rt;
        } else if (!caps.implemented[uint32_t(t)]) {
            p.reason = "not in this build";
        } else {
            p.possible = true;
            p.path = rtPathFor(caps);
            p.reason = caps.ray_query ? "acceleration structures + ray query"
                                      : "RT pipeline without ray query";
        }
        if (p.possible && caps.kind == DeviceKind::Cpu && t != Tier::Raster)
            p.reason += " (device type CPU: affordable only if calibration says so)";
        out.push_back(std::move(p));
    }
    return out;
}

TierCost fitCost(Tier tier, const std::vector<CostSample>& samples) {
    // Minimise sum (a*v + b*m - t)^2 over the samples of this tier.
    double vv = 0, vm = 0, mm = 0, vt = 0, mt = 0;
    uint32_t n = 0;
    for (const auto& s : samples) {
        if (s.tier != tier || !(s.median_ms > 0.0)) continue;
        const double v = s.views, m = double(s.views) * s.width * s.height / 1e6;
        vv += v * v, vm += v * m, mm += m * m, vt += v * s.median_ms, mt += m * s.median_ms;
        ++n;
    }
    TierCost c{tier, 0.0, 0.0};
    if (n == 0 || mm <= 0.0) return c;
    const double det = vv * mm - vm * vm;
    if (n >= 2 && std::fabs(det) > 1e-9 * vv * mm) {
        c.per_view_ms = (vt * mm - mt * vm) / det;
        c.per_mpix_ms = (vv * mt - vm * vt) / det;
    }
    // A negative coefficient is noise; refit with the other alone.
    if (n < 2 || c.per_view_ms < 0.0 || c.per_mpix_ms < 0.0 || std::fabs(det) <= 1e-9 * vv * mm) {
        c.per_view_ms = 0.0;
        c.per_mpix_ms = mt / mm;
        if (c.per_mpix_ms < 0.0) c.per_mpix_ms = 0.0;
    }
    return c;
}

double targetFps(DeviceKind kind) {
    return kind == DeviceKind::Cpu ? 30.0 : 60.0;
}

std::string Decision::reasonLine() const {
    std::string out;
    for (const auto& r : reasons) out += (out.empty() ? "" : "; ") + r;
    return out;
}

TierPolicy::TierPolicy(Capabilities caps, std::vector<TierCost> costs, std::optional<Tier> forced)
    : m_caps(std::move(caps)), m_costs(std::move(costs)), m_forced(forced) {
    m_possible = possibleTiers(m_caps);
}

std::string TierPolicy::checkForced(const Capabilities& caps, Tier tier) {
    const auto p = possibleTiers(caps)[uint32_t(tier)];
    if (p.possible) return {};
    const std::string on = caps.device_name.empty() ? "" : " on " + caps.device_name;
    return std::string(tierName(tier)) + " is not possible" + on + ": " + p.reason;
}

const TierCost* TierPolicy::cost(Tier tier) const {
    for (const auto& c : m_costs)
        if (c.tier == tier) return &c;
    return nullptr;
}

void TierPolicy::setCost(const TierCost& cost) {
    for (auto& c : m_costs)
        if (c.tier == cost.tier) {
            c = cost;
            return;
        }
    m_costs.push_back(cost);
}

double TierPolicy::predict(const Rung& r, const Workload& w) const {
    const TierCost* c = cost(r.tier);
    if (!c) return INFINITY;
    const double s = kScales[r.scale_index];
    return c->predict(w.views, double(w.views) * w.width * w.height * s * s / 1e6);
}

bool TierPolicy::better(const Rung& a, const Rung& b) const {
    if (a.tier != b.tier) return uint32_t(a.tier) > uint32_t(b.tier);
    return a.scale_index < b.scale_index;
}

Decision TierPolicy::make(const Rung& r, const Workload& w, double budget) const {
    Decision d;
    d.tier = r.tier;
    d.path = r.tier == Tier::Raster ? RtPath::None : m_possible[uint32_t(r.tier)].path;
    d.policy_scale = kScales[r.scale_index];
    d.predicted_ms = predict(r, w);
    d.budget_ms = budget;
    d.forced = m_forced.has_value();
    return d;
}

std::optional<Decision> TierPolicy::tryTier(Tier t, const Workload& work, double budget,
                                            std::vector<std::string>& reasons) const {
    const uint32_t smallest = uint32_t(kScales.size() - 1);
    const Possibility& p = m_possible[uint32_t(t)];
    const std::string name = tierName(t);
    if (!p.possible) {
        if (t == Tier::RtShadows || m_forced) reasons.push_back(name + ": " + p.reason);
        return std::nullopt;
    }
    if (!cost(t)) {
        reasons.push_back(name + " not calibrated");
        if (!m_forced) return std::nullopt;
    }
    bool fits_without_margin = false;
    for (uint32_t si = 0; si < kScales.size(); ++si) {
        const Rung r{t, si};
        const double pred = predict(r, work);
        const bool up = m_current_rung && better(r, *m_current_rung);
        if (pred <= (up ? budget * kUpgradeMargin : budget)) {
            reasons.push_back(name + " " + ms(pred) + " for " + viewsText(work, kScales[si]) +
                              " <= " + (up ? "85 % of budget " : "budget ") + ms(budget));
            return make(r, work, budget);
        }
        fits_without_margin = fits_without_margin || pred <= budget;
    }
    reasons.push_back(name + " " + ms(predict({t, 0}, work)) + " for " + viewsText(work, 1.0) +
                      " > budget " + ms(budget) +
                      (fits_without_margin ? " with 15 % to spare (hysteresis)"
                                           : " even at scale " + fmt("%.3g", kScales[smallest])));
    if (!m_forced) return std::nullopt;
    Decision d = make({t, smallest}, work, budget);
    d.floor = true;
    reasons.push_back("forced: " + name + " at the smallest scale");
    return d;
}

void TierPolicy::applyStreamScale(Decision& d, const Workload& work) {
    d.scale = std::min(d.policy_scale, work.stream_scale);
    if (!(work.stream_scale < 1.0)) return;
    const std::string wish = "stream wants scale " + fmt("%.3g", work.stream_scale) +
                             (work.stream_reason.empty() ? "" : " (" + work.stream_reason + ")");
    if (work.stream_scale < d.policy_scale)
        d.reasons.push_back(wish + ", below the policy's " + fmt("%.3g", d.policy_scale) +
                            ": the smaller wins");
    else
        d.reasons.push_back(wish + ", the policy's " + fmt("%.3g", d.policy_scale) +
                            " is smaller and wins");
}

Decision TierPolicy::decide(const Workload& work) {
    const double budget = 1000.0 / targetFps(m_caps.kind);
    std::vector<std::string> reasons;
    reasons.push_back(std::string("device type ") +
                      (m_caps.kind == DeviceKind::Cpu ? "CPU" : "GPU") + ": target " +
                      fmt("%.0f fps", targetFps(m_caps.kind)) + ", budget " + ms(budget));
    const uint32_t smallest = uint32_t(kScales.size() - 1);
    std::optional<Decision> chosen;
    if (!m_possible[0].possible) {
        chosen = make({Tier::Raster, smallest}, work, budget);
        chosen->can_host = false;
        chosen->floor = true;
        reasons.push_back("cannot host: " + m_possible[0].reason);
    }
    for (uint32_t ti = kTierCount; ti-- > 0 && !chosen;) {
        if (m_forced && *m_forced != kAllTiers[ti]) continue;
        chosen = tryTier(kAllTiers[ti], work, budget, reasons);
    }
    if (!chosen) {
        chosen = make({Tier::Raster, smallest}, work, budget);
        chosen->floor = true;
        reasons.push_back("nothing fits: the floor, raster at scale " +
                          fmt("%.3g", kScales[smallest]));
    }
    if (m_forced) reasons.push_back(std::string("forced by --tier ") + tierName(*m_forced));
    if (chosen->path != RtPath::None) reasons.push_back(m_possible[uint32_t(chosen->tier)].reason);
    chosen->reasons = std::move(reasons);
    applyStreamScale(*chosen, work);
    uint32_t si = 0;
    while (si + 1 < kScales.size() && kScales[si] != chosen->policy_scale) ++si;
    m_current_rung = Rung{chosen->tier, si};
    m_current = chosen;
    return *chosen;
}

}  // namespace lantern::tier
