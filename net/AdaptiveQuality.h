// AdaptiveQuality: one remote peer's streaming controller (DESIGN §9: "packet loss, delay,
// jitter → adaptive quality lowers JPEG quality / scale / rate; no stalls"). From one
// LinkReport per window it estimates the deliverable rate and picks the JPEG quality,
// resolution scale and frame-rate cap whose predicted bytes fit in ~80 % of it, plus the
// pacing rate to hand to NetThread::setPacing.
//
// Contract: pure logic, a value type; no sockets, no threads, no clock (each report carries
// now_us). Owned by whoever owns the peer on the host (one per peer), called on one thread.
// Every input is untrusted (peer-reported counts may be stale, zero or absurd): it is
// clamped, never divided by unguarded, and cannot produce a setting outside the config.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace lantern::net {

struct AdaptiveConfig {
    uint32_t max_kbps = 0;         // hard cap on the frame rate of bits (config), 0 = none
    uint32_t min_kbps = 200;       // the estimate never falls below this
    uint32_t initial_kbps = 8000;  // first estimate, before any report
    int min_quality = 40, max_quality = 90;   // JPEG quality, integers, steps of 5
    double min_scale = 0.5, max_scale = 1.0;  // resolution scale per axis
    uint32_t min_fps = 10, max_fps = 60;      // frame-rate cap
    double target_utilization = 0.8;          // choose settings whose rate fits this share
    // Bytes of one frame at max quality and max scale before anything was measured
    // (640x360, busy scene: ~60 kB). Learned from LinkReport::mean_bytes_per_frame.
    double initial_bytes_per_frame = 60'000;
};

// One report window, assembled by the host from NetThread::peerStats deltas, its own frame
// loop and the peer's latest TelemetrySummary. Every field may be 0 ("unknown").
struct LinkReport {
    uint64_t now_us = 0;                // host clock at the end of the window
    uint64_t window_us = 0;             // length of the window; 0 = ignore the report
    uint64_t bytes_sent = 0;            // frame payload bytes handed to ENet in the window
    uint32_t frames_sent = 0;           // frames whose slices went out (any of them)
    uint32_t frames_offered = 0;        // frames the render loop produced for this peer
    uint32_t slices_sent = 0;           // slices handed to ENet in the window
    uint32_t slices_received = 0;       // peer-reported (TelemetrySummary, may lag a window)
    uint32_t slices_lost = 0;           // peer-reported; both 0 = no fresh summary this window
    uint32_t rtt_us = 0;                // latest RTT (ClockSync); 0 = unknown
    uint32_t pacer_oldest_wait_us = 0;  // PeerSendStats::oldest_wait_us at the window end
    uint64_t pacer_superseded = 0;      // slices superseded in the pacer in this window
    double mean_bytes_per_frame = 0;    // mean encoded bytes of the frames sent; 0 = none
    uint64_t padding_bytes_sent = 0;    // Padding (probe) bytes handed to ENet in the window
};

struct StreamSettings {
    int quality = 90;       // JPEG quality in [min_quality, max_quality]
    double scale = 1.0;     // resolution scale in [min_scale, max_scale]
    uint32_t fps_cap = 60;  // frame-rate cap in [min_fps, max_fps]
    bool operator==(const StreamSettings&) const = default;
};

struct QualityDecision {
    StreamSettings settings;
    uint64_t pacing_bytes_per_second = 0;  // for NetThread::setPacing
    uint64_t deliverable_bps = 0;          // the controller's rate estimate, bits/s
    double predicted_bps = 0;              // the chosen settings' predicted rate, bits/s
    bool changed = false;                  // settings differ from the previous decision
    // The link has shown a limit (a congestion measured, or the config's hard cap): only
    // then is pacing at deliverable_bps worth its latency; an unlimited LAN link may take
    // a frame as one burst.
    bool limit_known = false;
    // Filler to add on the frames channel for the next window (NetThread::setPadding): a
    // padding probe of the known capacity, 0 when none runs.
    uint64_t padding_bytes_per_second = 0;
    std::string reason;  // short, for telemetry ("loss 4.1%: down", ...)
};

class AdaptiveQuality {
public:
    explicit AdaptiveQuality(AdaptiveConfig config = {});

    // One window's evidence in, the settings for the next window out.
    const QualityDecision& update(const LinkReport& report);
    const QualityDecision& current() const { return m_decision; }
    // The config's hard cap may change at run time (0 = none).
    void setMaxKbps(uint32_t max_kbps) { m_config.max_kbps = max_kbps; }

    // The byte model: predicted bytes of one frame at these settings.
    double predictBytesPerFrame(int quality, double scale) const;
    double deliverableBytesPerSecond() const;

private:
    enum class Signal : uint8_t { Clean, NoFeedback, PacerBacklog, Congested };
    Signal classify(const LinkReport& r, double& loss, double& queue_delay_us);
    void updateEstimate(const LinkReport& r, Signal signal, double loss, double sent_Bps,
                        bool probe_failed);
    void learnBytes(const LinkReport& r);
    StreamSettings choose(double budget_Bps) const;
    double predictBps(const StreamSettings& s) const;  // bytes/s
    // Ordering of the ladder: frame rate first, then scale, then quality (see .cpp).
    static bool better(const StreamSettings& a, const StreamSettings& b);
    void decide(const LinkReport& r, Signal signal, const std::string& why, bool probe_failed,
                bool pad_blamed);
    uint64_t upgradeHold() const;
    // Padding probes (see .cpp): whether this window's congestion is the probe's doing, the
    // verdict at the probe's end, and whether to start one.
    bool padBlamed(const LinkReport& r, Signal signal) const;
    void padVerdict(const LinkReport& r, Signal signal, double loss, double queue_delay_us,
                    double total_Bps, std::string& why);
    void maybeStartPadProbe(const LinkReport& r, Signal signal, double sent_Bps);

    AdaptiveConfig m_config;
    QualityDecision m_decision;
    double m_estimate_Bps;      // deliverable rate of the link, bytes/s (no hard cap)
    double m_capacity_Bps = 0;  // delivered rate at the last congestion; 0 = unknown
    uint64_t m_last_congestion_us = 0;
    double m_last_clean_sent_Bps = 0;  // sent rate of the last clean window
    uint64_t m_hold_until_us = 0;      // no increase (and no second decrease) before this
    uint64_t m_last_change_us = 0;
    bool m_have_change = false;
    uint64_t m_last_upgrade_us = 0;
    bool m_have_upgrade = false;
    StreamSettings m_last_good;  // held clean for kGoodAfterUs
    bool m_have_good = false;
    double m_bytes_k;          // learned bytes at max quality/scale (the model's constant)
    double m_offered_fps = 0;  // frames the render loop offers, EWMA; 0 = unknown
    // The padding probe in flight: until when it pads, at what rate, clean so far, the bytes
    // it saw sent; when a congestion can still be its doing; the wait before the next.
    uint64_t m_pad_until_us = 0;       // 0 = none running; its verdict is due then
    uint64_t m_pad_fill_until_us = 0;  // filler sent until then
    uint64_t m_pad_Bps = 0;
    bool m_pad_clean = true;
    double m_pad_total_bytes = 0;
    uint64_t m_pad_window_us = 0;
    uint64_t m_pad_blame_until_us = 0;
    uint64_t m_pad_last_end_us = 0;
    uint64_t m_pad_wait_us;
    std::array<uint32_t, 32> m_rtt_ring{};  // recent RTTs for the windowed minimum
    size_t m_rtt_next = 0;
};

}  // namespace lantern::net
