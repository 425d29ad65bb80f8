// The adaptive controller: rate estimate (AIMD with a remembered capacity and backed-off
// padding probes), a learned bytes-per-frame model, and a ladder choice with hysteresis.
#include "net/AdaptiveQuality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace lantern::net {
namespace {

constexpr double kMicro = 1e6;
constexpr double kMaxRateBps = 10e9 / 8;  // 10 Gbit/s in bytes/s: beyond any LAN
constexpr int kQualityStep = 5;           // each quality needs its JpegTables sent once: few levels
constexpr std::array<double, 5> kScales = {1.0, 0.875, 0.75, 0.625, 0.5};
constexpr std::array<uint32_t, 9> kFps = {60, 50, 40, 30, 24, 20, 15, 12, 10};

// Congestion: more than 5 % of slices lost (out of at least 20 reported), or the RTT above
// the recent minimum by more than 40 ms (a standing queue at the bottleneck). Wi-Fi loses
// a percent or two without any congestion; cutting the rate for that only blurs the view.
constexpr double kLossCongested = 0.05;
constexpr uint32_t kMinSlicesForLoss = 20;
constexpr double kQueueDelayCongestedUs = 40'000;
// Our own pacing queue holding a slice this long means we produce more than we pace.
constexpr uint32_t kPacerBacklogUs = 100'000;

constexpr double kDecrease = 0.9;         // of the delivered rate, on congestion
constexpr double kFastIncrease = 1.5;     // per clean window while the capacity is unknown
constexpr double kRecoverIncrease = 1.1;  // per clean window back up to the known capacity
constexpr double kForgetAbove = 1.3;      // clean this far above it: the link changed
constexpr double kSameCapacity = 0.2;     // a congestion within ±20 % of the last one
// Padding probes: once a capacity is known and the ladder wants more than it, the host pads
// the frames channel up to 1.35x the capacity for two windows, frames untouched, and judges
// one window later (the peer's loss counts lag a window; RTT shows a queue at once).
// Strictly clean (no report with loss over 2 % or a queue over 15 ms: a probe near the
// limit must not pass) with at least 1.15x delivered: the link opened, so the capacity is
// forgotten and the rate climbs as from a start. Not congested but not strictly clean, at
// least 1.05x delivered: the capacity was an underestimate and grows 5 %. Congested: the
// probe's doing, so rate and settings stay and the next probe waits twice as long (1 s to
// 2 s). Probing with filler instead of better settings costs no visible change when it
// fails, only a short queue at the bottleneck.
constexpr double kPadProbeGain = 1.35;
constexpr double kPadOpenShare = 1.15;  // clean and this far above the capacity: opened
constexpr double kPadRaise = 1.05;      // clean, less far: the capacity grows this much
constexpr double kPadLossClean = 0.02;
constexpr double kPadQueueCleanUs = 15'000;
constexpr uint64_t kPadFillUs = 500'000;   // padding on
constexpr uint64_t kPadProbeUs = 750'000;  // verdict
constexpr uint64_t kPadInitialWaitUs = 1'000'000;
constexpr uint64_t kPadMaxWaitUs = 2'000'000;
constexpr double kMaxPadBps = 100e6 / 8;   // 100 Mbit/s of filler at most
constexpr double kAppLimitedFactor = 3.0;  // the estimate stays within 3x what we sent

// Hysteresis: choose at target_utilization (0.8), keep current settings until their
// predicted rate passes 95 % of the deliverable rate, and upgrade at most once per second
// (twice while the capacity is unknown: climbing fast is then the point). Settings held
// clean for a second are "last good": a probe that congests goes straight back to them.
constexpr double kDowngradeShare = 0.95;
constexpr uint64_t kUpgradeHoldUs = 1'000'000;
constexpr uint64_t kFastUpgradeHoldUs = 500'000;
constexpr double kMinUpgradeGain = 1.15;  // an upgrade worth a change: >= 15 % more bytes
constexpr uint64_t kGoodAfterUs = 1'000'000;
constexpr uint64_t kProbeBlameUs = 1'000'000;  // congestion this soon after an upgrade
constexpr double kBytesLearnRate = 0.3;

// Relative JPEG size against quality: roughly 3.7x between q40 and q90 for game content,
// steepening towards q100 as the quantisers approach 1. The constant is learned.
double qualityShape(int q) {
    return 1.0 / (1.0 + 0.12 * double(100 - std::clamp(q, 1, 100)));
}

double finiteOr(double v, double fallback) {
    return std::isfinite(v) ? v : fallback;
}

}  // namespace

AdaptiveQuality::AdaptiveQuality(AdaptiveConfig config) : m_config(config) {
    m_config.min_quality = std::clamp(m_config.min_quality, 1, 100);
    m_config.max_quality = std::clamp(m_config.max_quality, m_config.min_quality, 100);
    m_config.min_scale = std::clamp(finiteOr(m_config.min_scale, 0.5), 0.125, 1.0);
    m_config.max_scale = std::clamp(finiteOr(m_config.max_scale, 1.0), m_config.min_scale, 1.0);
    m_config.min_fps = std::clamp<uint32_t>(m_config.min_fps, 1, 240);
    m_config.max_fps = std::clamp<uint32_t>(m_config.max_fps, m_config.min_fps, 240);
    m_config.target_utilization = std::clamp(finiteOr(m_config.target_utilization, 0.8), 0.1, 1.0);
    m_config.min_kbps = std::max<uint32_t>(m_config.min_kbps, 1);
    m_estimate_Bps = std::max(m_config.initial_kbps, m_config.min_kbps) * 1000.0 / 8;
    m_bytes_k = std::clamp(finiteOr(m_config.initial_bytes_per_frame, 60'000), 100.0, 1e7);
    m_pad_wait_us = kPadInitialWaitUs;
    m_decision.settings = choose(m_config.target_utilization * deliverableBytesPerSecond());
    m_decision.pacing_bytes_per_second = uint64_t(deliverableBytesPerSecond());
    m_decision.deliverable_bps = uint64_t(deliverableBytesPerSecond() * 8);
    m_decision.predicted_bps = predictBps(m_decision.settings) * 8;
    m_decision.reason = "initial";
}

double AdaptiveQuality::deliverableBytesPerSecond() const {
    double d = m_estimate_Bps;
    if (m_config.max_kbps != 0) d = std::min(d, m_config.max_kbps * 1000.0 / 8);
    return d;
}

double AdaptiveQuality::predictBytesPerFrame(int quality, double scale) const {
    double s = scale / m_config.max_scale;
    return m_bytes_k * s * s * qualityShape(quality) / qualityShape(m_config.max_quality);
}

double AdaptiveQuality::predictBps(const StreamSettings& s) const {
    double fps = double(s.fps_cap);
    if (m_offered_fps > 0) fps = std::min(fps, m_offered_fps);  // the render loop is slower
    return predictBytesPerFrame(s.quality, s.scale) * fps;
}

// Ladder order, most important first: frame rate, then scale, then quality; so the
// controller lowers quality first, then scale, then frame rate. Why: quality is the
// cheapest knob (3.7x in bytes across 40–90, no resolution switch, tables are cached per
// level); scale next (a visible resolution switch, the peer upscales); frame rate last,
// because in a game it is input-to-photon latency and motion, which matter most.
bool AdaptiveQuality::better(const StreamSettings& a, const StreamSettings& b) {
    if (a.fps_cap != b.fps_cap) return a.fps_cap > b.fps_cap;
    if (a.scale != b.scale) return a.scale > b.scale;
    return a.quality > b.quality;
}

StreamSettings AdaptiveQuality::choose(double budget_Bps) const {
    std::vector<uint32_t> fps_levels{m_config.max_fps};
    for (uint32_t f : kFps)
        if (f < m_config.max_fps && f >= m_config.min_fps) fps_levels.push_back(f);
    if (fps_levels.back() != m_config.min_fps) fps_levels.push_back(m_config.min_fps);
    std::vector<double> scale_levels{m_config.max_scale};
    for (double s : kScales)
        if (s < m_config.max_scale && s >= m_config.min_scale) scale_levels.push_back(s);
    if (scale_levels.back() != m_config.min_scale) scale_levels.push_back(m_config.min_scale);
    for (uint32_t f : fps_levels) {
        for (double s : scale_levels) {
            for (int q = m_config.max_quality;;
                 q = std::max(q - kQualityStep, m_config.min_quality)) {
                StreamSettings c{q, s, f};
                if (predictBps(c) <= budget_Bps) return c;
                if (q == m_config.min_quality) break;
            }
        }
    }
    return {m_config.min_quality, m_config.min_scale, m_config.min_fps};
}

AdaptiveQuality::Signal AdaptiveQuality::classify(const LinkReport& r, double& loss,
                                                  double& queue_delay_us) {
    loss = 0;
    queue_delay_us = 0;
    uint64_t reported = uint64_t(r.slices_received) + r.slices_lost;
    bool fresh = reported > 0;
    if (reported >= kMinSlicesForLoss) loss = double(r.slices_lost) / double(reported);
    if (r.rtt_us > 0) {
        m_rtt_ring[m_rtt_next] = r.rtt_us;
        m_rtt_next = (m_rtt_next + 1) % m_rtt_ring.size();
        uint32_t min_rtt = r.rtt_us;
        for (uint32_t v : m_rtt_ring)
            if (v > 0) min_rtt = std::min(min_rtt, v);
        queue_delay_us = double(r.rtt_us - min_rtt);
    }
    if (loss > kLossCongested || queue_delay_us > kQueueDelayCongestedUs) return Signal::Congested;
    // A frame now and then superseded in our pacer is the latest-frame-wins policy at work
    // on a bursty render loop, not a standing backlog: only a share of slices counts.
    const uint64_t superseded_floor = std::max<uint64_t>(2, r.slices_sent / 20);
    if (r.pacer_oldest_wait_us > kPacerBacklogUs || r.pacer_superseded > superseded_floor)
        return Signal::PacerBacklog;
    return fresh ? Signal::Clean : Signal::NoFeedback;
}

void AdaptiveQuality::updateEstimate(const LinkReport& r, Signal signal, double loss,
                                     double sent_Bps, bool probe_failed) {
    double min_Bps = m_config.min_kbps * 1000.0 / 8;
    if (signal == Signal::Congested && r.now_us >= m_hold_until_us) {
        // Loss reports lag a window, so in a delay-detected congestion `sent` overstates
        // what got through; the last clean window's rate is a safer bound on capacity.
        double delivered = sent_Bps * (1 - loss);
        if (m_last_clean_sent_Bps > 0) delivered = std::min(delivered, m_last_clean_sent_Bps);
        bool same = m_capacity_Bps > 0 &&
                    std::abs(delivered - m_capacity_Bps) <= kSameCapacity * m_capacity_Bps;
        if (!same) m_pad_wait_us = kPadInitialWaitUs;  // a new limit: probe it soon
        m_capacity_Bps = same ? 0.5 * (m_capacity_Bps + delivered) : delivered;
        double before = m_estimate_Bps;
        m_estimate_Bps = std::min(m_estimate_Bps, delivered) * kDecrease;
        // A failed probe says the last good settings were fine: keep room for them.
        if (probe_failed)
            m_estimate_Bps = std::max(m_estimate_Bps,
                                      std::min(before, predictBps(m_last_good) / kDowngradeShare));
        m_last_congestion_us = r.now_us;
        // The queue needs a window or two to drain and the peer's counts lag: don't cut twice.
        m_hold_until_us = r.now_us + 2 * r.window_us;
    } else if (signal == Signal::Clean && r.now_us >= m_hold_until_us) {
        // What got through, not what was sent: a window "clean" at a few percent loss (under
        // kLossCongested, with a standing queue the windowed RTT minimum has forgotten)
        // would otherwise teach a capacity above the link's, and the stream then settles
        // at that loss (a netns tbf cap of 3.5 Mbit/s was sent 3.53 Mbit/s of payload).
        const double delivered = sent_Bps * (1 - loss);
        m_last_clean_sent_Bps = delivered;
        const double before_increase = m_estimate_Bps;
        if (m_capacity_Bps <= 0) {
            m_estimate_Bps *= kFastIncrease;
        } else if (m_estimate_Bps < m_capacity_Bps) {
            m_estimate_Bps = std::min(m_capacity_Bps, m_estimate_Bps * kRecoverIncrease);
        }
        // Above a known capacity only padding probes look (maybeStartPadProbe).
        if (m_capacity_Bps > 0 && delivered > kForgetAbove * m_capacity_Bps) {
            m_capacity_Bps = 0;  // delivered clean well above the old capacity: it changed
        } else if (m_capacity_Bps > 0 && loss <= kPadLossClean) {
            m_capacity_Bps = std::max(m_capacity_Bps, delivered);  // shown to get through
        }
        // App-limited: never *grow* far beyond what we have shown the link can carry. A
        // clean window with little sent (a slow render loop, a stall) is no evidence
        // against the link, so it caps the increase but never cuts the estimate.
        m_estimate_Bps = std::min(
            m_estimate_Bps, std::max({kAppLimitedFactor * sent_Bps, before_increase, min_Bps}));
    }
    m_estimate_Bps = std::clamp(finiteOr(m_estimate_Bps, min_Bps), min_Bps, kMaxRateBps);
}

void AdaptiveQuality::learnBytes(const LinkReport& r) {
    const StreamSettings& s = m_decision.settings;
    if (r.frames_offered > 0 && r.window_us > 0) {
        double offered = double(r.frames_offered) * kMicro / double(r.window_us);
        // Smoothed: a software renderer's frame time swings with what is in view, and a
        // budget that follows every swing flaps the settings.
        // frames_offered counts what the render loop made before our fps cap, so it is
        // the loop's own rate whatever the cap is now.
        m_offered_fps = m_offered_fps > 0 ? 0.7 * m_offered_fps + 0.3 * offered : offered;
    }
    double m = r.mean_bytes_per_frame;
    if (!(m > 0) || !std::isfinite(m) || r.frames_sent == 0) return;
    double shape = predictBytesPerFrame(s.quality, s.scale) / m_bytes_k;
    double observed = std::clamp(m / shape, 100.0, 1e7);
    m_bytes_k += kBytesLearnRate * (observed - m_bytes_k);
}

uint64_t AdaptiveQuality::upgradeHold() const {
    return m_capacity_Bps > 0 ? kUpgradeHoldUs : kFastUpgradeHoldUs;
}

const QualityDecision& AdaptiveQuality::update(const LinkReport& r) {
    if (r.window_us == 0) {
        m_decision.changed = false;
        m_decision.reason = "empty window: hold";
        return m_decision;
    }
    double sent_Bps = std::min(double(r.bytes_sent) * kMicro / double(r.window_us), kMaxRateBps);
    double loss = 0, queue_delay_us = 0;
    Signal signal = classify(r, loss, queue_delay_us);
    const StreamSettings& cur = m_decision.settings;
    if (signal == Signal::Clean && r.now_us - m_last_change_us >= kGoodAfterUs)
        m_last_good = cur, m_have_good = true;
    const double pad_Bps =
        std::min(double(r.padding_bytes_sent) * kMicro / double(r.window_us), kMaxRateBps);
    const bool pad_blamed = padBlamed(r, signal);
    bool probe_failed = signal == Signal::Congested && r.now_us >= m_hold_until_us && m_have_good &&
                        better(cur, m_last_good) && m_have_upgrade &&
                        r.now_us - m_last_upgrade_us <= kProbeBlameUs && !pad_blamed;
    if (pad_blamed) {
        // The filler congested the link, not the frames: stop it, keep rate and settings,
        // let the queue drain, wait longer before the next probe.
        m_pad_until_us = 0;
        m_pad_blame_until_us = 0;
        m_pad_last_end_us = r.now_us;
        m_pad_wait_us = std::min(m_pad_wait_us * 2, kPadMaxWaitUs);
        m_hold_until_us = r.now_us + 2 * r.window_us;
    } else {
        updateEstimate(r, signal, loss, sent_Bps, probe_failed);
    }
    learnBytes(r);
    char why[96];
    switch (signal) {
        case Signal::Congested:
            std::snprintf(why, sizeof why, "congested (loss %.1f%%, queue %.0f ms)", loss * 100,
                          queue_delay_us / 1000);
            break;
        case Signal::PacerBacklog:
            std::snprintf(why, sizeof why, "pacer backlog (%u ms)", r.pacer_oldest_wait_us / 1000);
            break;
        case Signal::NoFeedback:
            std::snprintf(why, sizeof why, "no peer feedback");
            break;
        case Signal::Clean:
            std::snprintf(why, sizeof why, "clean");
            break;
    }
    std::string text = why;
    if (pad_blamed) text += ", padding probe failed";
    if (!pad_blamed && m_pad_until_us != 0)
        padVerdict(r, signal, loss, queue_delay_us, (sent_Bps + pad_Bps) * (1 - loss), text);
    decide(r, signal, text, probe_failed, pad_blamed);
    maybeStartPadProbe(r, signal, sent_Bps);
    const bool filling = m_pad_until_us != 0 && r.now_us + r.window_us / 2 < m_pad_fill_until_us;
    m_decision.padding_bytes_per_second = filling ? m_pad_Bps : 0;
    return m_decision;
}

bool AdaptiveQuality::padBlamed(const LinkReport& r, Signal signal) const {
    return signal == Signal::Congested &&
           (m_pad_until_us != 0 || (m_pad_blame_until_us != 0 && r.now_us <= m_pad_blame_until_us));
}

void AdaptiveQuality::padVerdict(const LinkReport& r, Signal signal, double loss,
                                 double queue_delay_us, double total_Bps, std::string& why) {
    if (signal != Signal::Clean || loss > kPadLossClean || queue_delay_us > kPadQueueCleanUs)
        m_pad_clean = false;
    if (r.now_us <= m_pad_fill_until_us + r.window_us / 2) {  // a window the filler was in
        m_pad_total_bytes += total_Bps * double(r.window_us) / kMicro;
        m_pad_window_us += r.window_us;
    }
    if (r.now_us + r.window_us / 2 < m_pad_until_us) return;  // the last window is still to come
    const double mean_Bps =
        m_pad_total_bytes * kMicro / double(std::max<uint64_t>(1, m_pad_window_us));
    m_pad_until_us = 0;
    m_pad_last_end_us = r.now_us;
    m_pad_blame_until_us = r.now_us + r.window_us;
    char text[96];
    const bool clean = m_pad_clean && m_capacity_Bps > 0;
    if (clean && mean_Bps >= kPadOpenShare * m_capacity_Bps) {
        std::snprintf(text, sizeof text, ", padding probe clean at %.2f Mbit/s: link opened",
                      mean_Bps * 8 / 1e6);
        m_capacity_Bps = 0;
        m_estimate_Bps = std::max(m_estimate_Bps, mean_Bps);
        m_pad_wait_us = kPadInitialWaitUs;
        m_pad_blame_until_us = 0;  // final: a later congestion is the new rate's
    } else if (m_capacity_Bps > 0 && mean_Bps >= kPadRaise * m_capacity_Bps) {
        // Not congested, if not strictly clean either: the link carried more than the
        // capacity says. A small step, since a queue grew: the old figure was measured.
        std::snprintf(text, sizeof text, ", padding probe carried %.2f Mbit/s: capacity +5%%",
                      mean_Bps * 8 / 1e6);
        m_capacity_Bps *= kPadRaise;
    } else {
        std::snprintf(text, sizeof text, ", padding probe inconclusive (%.2f Mbit/s%s)",
                      mean_Bps * 8 / 1e6, m_pad_clean ? "" : ", no clean feedback");
    }
    why += text;
}

void AdaptiveQuality::maybeStartPadProbe(const LinkReport& r, Signal signal, double sent_Bps) {
    if (m_pad_until_us != 0 || signal != Signal::Clean || r.now_us < m_hold_until_us) return;
    if (m_capacity_Bps <= 0) return;  // no limit known: the estimate climbs by itself
    if (m_config.max_kbps != 0 && m_estimate_Bps >= m_config.max_kbps * 1000.0 / 8) return;
    if (m_pad_blame_until_us != 0 && r.now_us <= m_pad_blame_until_us) return;
    const uint64_t since = std::max(m_last_congestion_us, m_pad_last_end_us);
    if (r.now_us < since + m_pad_wait_us) return;
    // Worth a probe only where the ladder wants more than the estimate gives.
    if (!better(choose(kMaxRateBps), m_decision.settings)) return;
    const double target = kPadProbeGain * std::max(m_capacity_Bps, m_estimate_Bps);
    if (target <= sent_Bps) return;
    m_pad_Bps = uint64_t(std::min(target - sent_Bps, kMaxPadBps));
    m_pad_until_us = r.now_us + kPadProbeUs;
    m_pad_fill_until_us = r.now_us + kPadFillUs;
    m_pad_clean = true;
    m_pad_total_bytes = 0;
    m_pad_window_us = 0;
}

void AdaptiveQuality::decide(const LinkReport& r, Signal signal, const std::string& why,
                             bool probe_failed, bool pad_blamed) {
    double deliverable = deliverableBytesPerSecond();
    StreamSettings cur = m_decision.settings;
    StreamSettings best = choose(m_config.target_utilization * deliverable);
    StreamSettings next = cur;
    const char* verdict = "hold";
    if (better(cur, best)) {
        // Down at once when the link complains or the current settings no longer fit.
        // During the hold after a cut, congestion reports are the old queue draining.
        bool overload = predictBps(cur) > kDowngradeShare * deliverable;
        bool complaint =
            (signal == Signal::Congested && r.now_us >= m_hold_until_us && !pad_blamed) ||
            signal == Signal::PacerBacklog;
        if (overload || complaint) {
            next = best;
            verdict = "down";
        }
    } else if (better(best, cur) && signal == Signal::Clean &&
               predictBps(best) >= kMinUpgradeGain * predictBps(cur) &&
               (!m_have_change || r.now_us - m_last_change_us >= upgradeHold())) {
        next = best;
        verdict = "up";
        m_last_upgrade_us = r.now_us;
        m_have_upgrade = true;
    }
    if (probe_failed) {
        next = better(m_last_good, best) ? m_last_good : best;
        verdict = "probe failed, back";
    }
    m_decision.changed = !(next == cur);
    if (m_decision.changed) {
        m_last_change_us = r.now_us;
        m_have_change = true;
    }
    m_decision.settings = next;
    m_decision.pacing_bytes_per_second = uint64_t(deliverable);
    m_decision.deliverable_bps = uint64_t(deliverable * 8);
    m_decision.limit_known = m_capacity_Bps > 0 || m_config.max_kbps != 0;
    m_decision.predicted_bps = predictBps(next) * 8;
    char text[160];
    std::snprintf(text, sizeof text, "%s: %s to q%d s%.3f %ufps at %.2f Mbit/s", why.c_str(),
                  verdict, next.quality, next.scale, next.fps_cap, deliverable * 8 / 1e6);
    m_decision.reason = text;
}

}  // namespace lantern::net
