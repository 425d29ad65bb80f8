#include "session/TierInPlay.h"

#include <cstdio>

#include "session/GameHost.h"

namespace lantern::session {

namespace {

// The reason that names the chosen tier's cost ("raster 11.0 ms for 1 view ..."), else
// the last one.
std::string_view deciding(const tier::Decision& d) {
    const std::string prefix = std::string(tier::tierName(d.tier)) + " ";
    for (const auto& r : d.reasons)
        if (r.rfind(prefix, 0) == 0) return r;
    return d.reasons.empty() ? std::string_view() : std::string_view(d.reasons.back());
}

std::string workloadText(const tier::Workload& w) {
    return std::to_string(w.views) + (w.views == 1 ? " view of " : " views of ") +
           std::to_string(w.width) + "x" + std::to_string(w.height);
}

}  // namespace

Result<TierInPlay> TierInPlay::choose(GameHost& game, const TierInPlayDesc& desc) {
    TierInPlay t;
    RenderSession& session = game.session();
    if (!desc.calibrate) {
        // A forced tier is taken as it is; otherwise raster, unmeasured.
        if (auto why = checkForcedTier(session, desc.forced); !why.empty()) return makeError(why);
        t.m_decision.reasons = {"not calibrated (--no-calibration)"};
        if (desc.forced) {
            t.m_decision.tier = *desc.forced;
            t.m_decision.forced = true;
            t.m_decision.path = tier::rtPathFor(tierCapabilities(session.device().info()));
            if (t.m_decision.tier == tier::Tier::Raster) t.m_decision.path = tier::RtPath::None;
            t.m_decision.reasons.push_back(std::string("forced by --tier ") +
                                           tier::tierName(*desc.forced));
        }
        applyTier(session.renderer(), t.m_decision.tier);
        std::fprintf(stderr, "tier %s (not calibrated): %s\n", tier::tierName(t.m_decision.tier),
                     t.m_decision.reasonLine().c_str());
        return t;
    }
    const auto& rd = session.renderer().desc();
    tier::Workload work;
    work.views = 1;
    work.width = std::min(640u, rd.max_width);
    work.height = std::min(360u, rd.max_height);
    auto h = startHostTier(session, {}, desc.forced, work, desc.known);
    if (!h) return makeError(h.error());
    t.m_decision = h->decision;
    t.m_source = h->calibration.source;
    t.m_workload = workloadText(work);
    for (const auto& cost : h->costs) {
        if (cost.tier == tier::Tier::Raster) t.m_raster_ms = cost.predict(1, 0.2304);
        if (cost.tier == tier::Tier::RtShadows) t.m_rt_shadows_ms = cost.predict(1, 0.2304);
    }
    if (!desc.forced) {
        t.m_policy.emplace(tierCapabilities(session.device().info()), h->costs);
        t.m_policy->decide(work);  // the same first decision: its hysteresis starts there
    }
    return t;
}

double TierInPlay::update(GameHost& game, const tier::Workload& work,
                          telemetry::TelemetrySink* sink) {
    if (!m_policy || work.views == 0) return m_scale;
    tier::Decision d = m_policy->decide(work);
    const bool changed = d.tier != m_decision.tier || d.policy_scale != m_scale;
    m_decision = std::move(d);
    m_workload = workloadText(work);
    if (!changed) return m_scale;
    m_scale = m_decision.policy_scale;
    applyTier(game.session().renderer(), m_decision.tier);
    std::fprintf(stderr, "tier %s at scale %.3g for %s: %s\n", tier::tierName(m_decision.tier),
                 m_scale, m_workload.c_str(), m_decision.reasonLine().c_str());
    if (sink != nullptr) record(*sink);
    return m_scale;
}

// The `tier` record (DESIGN §8): the deciding reason with its figures (the record's one
// long text), and the numbers beside it; every reason line went to stderr.
void TierInPlay::record(telemetry::TelemetrySink& sink) const {
    const tier::Decision& d = m_decision;
    sink.record("tier", {{"tier", tier::tierName(d.tier)},
                         {"rt_path", tier::rtPathName(d.path)},
                         {"scale", d.scale},
                         {"policy_scale", d.policy_scale},
                         {"predicted_ms", d.predicted_ms},
                         {"budget_ms", d.budget_ms},
                         {"raster_ms", m_raster_ms},
                         {"rt_shadows_ms", m_rt_shadows_ms},
                         {"forced", d.forced ? 1 : 0},
                         {"floor", d.floor ? 1 : 0},
                         {"source", m_source},
                         {"workload", m_workload},
                         {"reason", deciding(d)}});
}

}  // namespace lantern::session
