// AdaptiveQuality (net/AdaptiveQuality.h) against a simulated link, in simulated time:
// a 60 fps frame source whose bytes follow quality and scale, the real host Pacer, a
// bottleneck of C bit/s with a drop-tail FIFO and a fixed propagation delay, and a peer
// whose slice counts reach the host one window late. Plus edge cases. No sockets.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <limits>
#include <map>

#include "net/AdaptiveQuality.h"
#include "net/Pacer.h"

using namespace lantern::net;

namespace {

constexpr uint64_t kStepUs = 1000;       // the host's ~1 kHz net loop
constexpr uint64_t kWindowUs = 250'000;  // one LinkReport per 250 ms
constexpr uint64_t kRenderFps = 60;
constexpr uint64_t kDelayUs = 10'000;  // one way
constexpr size_t kSlicePayload = 1100;

// The "true" encoder: 60 kB at q90 and full scale (640x360, busy scene), falling with
// the square of the scale and, less steeply than the controller's own model assumes, with
// quality; ±10 % per-frame noise from a fixed LCG so every run is the same.
struct FrameSource {
    uint32_t lcg = 12345;
    double noise() {
        lcg = lcg * 1664525u + 1013904223u;
        return 0.9 + 0.2 * double(lcg >> 8) / double(1u << 24);
    }
    size_t bytes(int quality, double scale) {
        double g = 0.12 + 0.88 * std::pow((quality - 20) / 70.0, 1.5);
        return size_t(60'000 * scale * scale * g * noise());
    }
};

struct Slice {
    uint32_t frame = 0;
    size_t wire = 0;
};

struct Sim {
    AdaptiveQuality controller;
    Pacer pacer{256 * 1024};
    FrameSource source;
    double capacity_Bps;  // bottleneck, wire bytes
    size_t buffer_bytes;  // drop-tail FIFO bound
    std::deque<Slice> bottleneck;
    size_t queued = 0;
    double tx_credit = 0;
    uint64_t now = 0;
    double fps_credit = 0;
    uint32_t next_frame = 1;
    std::map<uint32_t, uint64_t> produced_us;  // frame -> when it was encoded
    std::map<uint32_t, uint64_t> last_tx_us;   // frame -> its last slice off the bottleneck
    // Window accumulators.
    uint64_t w_bytes = 0, w_superseded_base = 0, w_pad_bytes = 0;
    uint64_t pad_bytes_total = 0;
    uint32_t w_frames_sent = 0, w_offered = 0, w_slices_sent = 0;
    uint32_t w_received = 0, w_lost = 0, lag_received = 0, lag_lost = 0;
    double w_frame_bytes = 0;
    uint32_t w_frames_encoded = 0;
    uint32_t last_sent_frame = 0;
    // History.
    std::vector<std::pair<uint64_t, double>> sent_bps;  // per window
    std::vector<std::pair<uint64_t, StreamSettings>> settings;
    int quality_changes = 0;

    Sim(AdaptiveConfig config, double capacity_bps)
        : controller(config), capacity_Bps(capacity_bps / 8) {
        buffer_bytes = size_t(std::max(30'000.0, capacity_Bps * 0.15));  // ~150 ms
        pacer.setRate(controller.current().pacing_bytes_per_second, 0);
    }

    void setCapacity(double bps) {
        capacity_Bps = bps / 8;
        buffer_bytes = size_t(std::max(30'000.0, capacity_Bps * 0.15));
    }

    void produceFrame() {
        const StreamSettings& s = controller.current().settings;
        ++w_offered;
        fps_credit += double(s.fps_cap) / double(kRenderFps);
        if (fps_credit < 1) return;
        fps_credit -= 1;
        uint32_t id = next_frame++;
        size_t total = source.bytes(s.quality, s.scale);
        produced_us[id] = now;
        w_frame_bytes += double(total);
        ++w_frames_encoded;
        for (size_t off = 0; off < total; off += kSlicePayload) {
            size_t n = std::min(kSlicePayload, total - off);
            pacer.push({std::vector<uint8_t>(n, uint8_t(id)), id, now}, now);
        }
    }

    void step() {
        if (now % (1'000'000 / kRenderFps) < kStepUs) produceFrame();
        std::vector<PacedPacket> out;
        pacer.release(now, out);
        for (PacedPacket& p : out) {
            if (p.padding) {  // filler takes the bottleneck like a slice; the peer ignores it
                w_pad_bytes += p.bytes.size();
                size_t wire = p.bytes.size() + kPacketOverheadBytes;
                if (queued + wire > buffer_bytes) continue;
                bottleneck.push_back({0, wire});
                queued += wire;
                continue;
            }
            auto frame = uint32_t(p.frame_key);
            w_bytes += p.bytes.size();
            ++w_slices_sent;
            if (frame != last_sent_frame) ++w_frames_sent, last_sent_frame = frame;
            size_t wire = p.bytes.size() + kPacketOverheadBytes;
            if (queued + wire > buffer_bytes) {
                ++w_lost;  // drop-tail
                continue;
            }
            bottleneck.push_back({frame, wire});
            queued += wire;
        }
        tx_credit += capacity_Bps * double(kStepUs) / 1e6;
        while (!bottleneck.empty() && tx_credit >= double(bottleneck.front().wire)) {
            tx_credit -= double(bottleneck.front().wire);
            queued -= bottleneck.front().wire;
            if (bottleneck.front().frame != 0) last_tx_us[bottleneck.front().frame] = now;
            if (bottleneck.front().frame != 0) ++w_received;
            bottleneck.pop_front();
        }
        if (bottleneck.empty()) tx_credit = std::min(tx_credit, 1500.0);  // idle earns nothing
        now += kStepUs;
        if (now % kWindowUs == 0) report();
    }

    void report() {
        LinkReport r;
        r.now_us = now;
        r.window_us = kWindowUs;
        r.bytes_sent = w_bytes;
        r.frames_sent = w_frames_sent;
        r.frames_offered = w_offered;
        r.slices_sent = w_slices_sent;
        r.slices_received = lag_received;  // the peer's summary arrives a window late
        r.slices_lost = lag_lost;
        r.rtt_us = uint32_t(2 * kDelayUs + double(queued) / capacity_Bps * 1e6);
        r.pacer_oldest_wait_us = uint32_t(pacer.oldestWaitUs(now));
        r.pacer_superseded = pacer.counters().superseded - w_superseded_base;
        r.mean_bytes_per_frame = w_frames_encoded ? w_frame_bytes / w_frames_encoded : 0;
        r.padding_bytes_sent = w_pad_bytes;
        pad_bytes_total += w_pad_bytes;
        w_pad_bytes = 0;
        StreamSettings before = controller.current().settings;
        const QualityDecision& d = controller.update(r);
        if (d.settings.quality != before.quality) ++quality_changes;
        pacer.setRate(d.pacing_bytes_per_second, now);
        pacer.setPadding(d.padding_bytes_per_second, now);
        if (std::getenv("AQ_TRACE"))
            std::printf("%6.2f sent %6.2f pad %6.2f rtt %5u lost %3u/%3u wait %6u | %s\n",
                        now / 1e6, double(w_bytes) * 8 / 0.25e6,
                        double(r.padding_bytes_sent) * 8 / 0.25e6, r.rtt_us / 1000, r.slices_lost,
                        r.slices_received, r.pacer_oldest_wait_us / 1000, d.reason.c_str());
        sent_bps.push_back({now, double(w_bytes) * 8 * 1e6 / double(kWindowUs)});
        settings.push_back({now, d.settings});
        lag_received = w_received, lag_lost = w_lost;
        w_bytes = 0, w_frames_sent = 0, w_offered = 0, w_slices_sent = 0;
        w_received = 0, w_lost = 0, w_frame_bytes = 0, w_frames_encoded = 0;
        w_superseded_base = pacer.counters().superseded;
    }

    void runUntil(uint64_t t_us) {
        while (now < t_us) step();
    }

    // Mean sent bit/s over [from, to).
    double meanSent(uint64_t from, uint64_t to) const {
        double sum = 0;
        int n = 0;
        for (auto& [t, v] : sent_bps)
            if (t > from && t <= to) sum += v, ++n;
        return n ? sum / n : 0;
    }
    // Per-second buckets of the sent rate over [from, to): min and max.
    std::pair<double, double> bucketRange(uint64_t from, uint64_t to) const {
        double lo = std::numeric_limits<double>::max(), hi = 0;
        for (uint64_t t = from; t < to; t += 1'000'000) {
            double m = meanSent(t, t + 1'000'000);
            lo = std::min(lo, m), hi = std::max(hi, m);
        }
        return {lo, hi};
    }
    // p95 of frame latency (encode to last slice off the bottleneck) over [from, to).
    double p95LatencyMs(uint64_t from, uint64_t to) const {
        std::vector<double> v;
        for (auto& [frame, t] : produced_us) {
            auto it = last_tx_us.find(frame);
            if (t >= from && t < to && it != last_tx_us.end()) v.push_back((it->second - t) / 1e3);
        }
        if (v.empty()) return 0;
        std::sort(v.begin(), v.end());
        return v[std::min(v.size() - 1, size_t(double(v.size()) * 0.95))];
    }
    int changesIn(uint64_t from, uint64_t to, bool quality_only) const {
        int n = 0;
        for (size_t i = 1; i < settings.size(); ++i) {
            if (settings[i].first <= from || settings[i].first > to) continue;
            const StreamSettings &a = settings[i - 1].second, &b = settings[i].second;
            n += quality_only ? a.quality != b.quality : !(a == b);
        }
        return n;
    }
    // Simulated seconds after `from` until the settings are at least `target` in every knob.
    double recoverySeconds(uint64_t from, const StreamSettings& target) const {
        for (auto& [t, s] : settings)
            if (t > from && s.quality >= target.quality && s.scale >= target.scale &&
                s.fps_cap >= target.fps_cap)
                return double(t - from) / 1e6;
        return 1e9;
    }
};

constexpr uint64_t kSec = 1'000'000;

// `bucket_lo`/`bucket_hi`: the band every 1-s bucket must stay in. With a hard cap that is
// the settle band itself; on a link that is itself the limit, failed probes overshoot (and
// the cut after them undershoots) for a second now and then, so the band is wider there.
void checkSettled(Sim& sim, double limit_bps, uint64_t from, uint64_t to, const char* what,
                  double bucket_lo = 0.6, double bucket_hi = 0.95) {
    double mean = sim.meanSent(from, to) / limit_bps;
    auto [lo, hi] = sim.bucketRange(from, to);
    double p95 = sim.p95LatencyMs(from, to);
    MESSAGE(std::string(what) << ": mean sent " << 100 * mean << " % of the limit, 1-s buckets "
                              << 100 * lo / limit_bps << "-" << 100 * hi / limit_bps
                              << " %, p95 latency " << p95 << " ms, changes (all/quality) "
                              << sim.changesIn(from, to, false) << "/"
                              << sim.changesIn(from, to, true));
    CHECK(mean >= 0.6);
    CHECK(mean <= 0.95);
    CHECK(lo >= bucket_lo * limit_bps);
    CHECK(hi <= bucket_hi * limit_bps);
    CHECK(p95 < 250);
}

}  // namespace

TEST_CASE("net adaptive: a 2000 kbit/s hard cap on a fast link settles, then lifts") {
    AdaptiveConfig config;
    Sim sim(config, 100e6);
    sim.runUntil(10 * kSec);
    StreamSettings before = sim.controller.current().settings;
    CHECK(before == StreamSettings{90, 1.0, 60});  // 28 Mbit/s fits 80 % of 100 Mbit/s
    sim.controller.setMaxKbps(2000);
    sim.runUntil(40 * kSec);
    checkSettled(sim, 2e6, 15 * kSec, 40 * kSec, "cap 2000 kbit/s");
    CHECK(sim.changesIn(20 * kSec, 40 * kSec, false) <= 6);
    sim.controller.setMaxKbps(0);
    sim.runUntil(50 * kSec);
    double rec = sim.recoverySeconds(40 * kSec, before);
    MESSAGE("cap lifted: back to q" << before.quality << " in " << rec << " s");
    CHECK(rec <= 5.0);
}

TEST_CASE("net adaptive: a link limited to 2000 kbit/s settles, then opens to 50 Mbit/s") {
    AdaptiveConfig config;
    Sim sim(config, 50e6);
    sim.runUntil(10 * kSec);
    StreamSettings before = sim.controller.current().settings;
    CHECK(before == StreamSettings{90, 1.0, 60});
    sim.setCapacity(2e6);
    sim.runUntil(40 * kSec);
    checkSettled(sim, 2e6, 15 * kSec, 40 * kSec, "link 2000 kbit/s", 0.45, 1.1);
    // Without a cap only probes above the known capacity can find out that the link opened.
    // They are padding (filler beside unchanged frames), so a failed one changes no setting:
    // before padding probes, probing with better settings cost 16 changes / 20 s and 9.75 s.
    const int changes = sim.changesIn(20 * kSec, 40 * kSec, false);
    MESSAGE("settled on the 2000 kbit/s link: " << changes << " changes in 20 s, "
                                                << sim.pad_bytes_total << " padding bytes");
    CHECK(changes <= 6);
    CHECK(sim.pad_bytes_total > 0);  // it did probe
    sim.setCapacity(50e6);
    sim.runUntil(52 * kSec);
    double rec = sim.recoverySeconds(40 * kSec, before);
    MESSAGE("link opened: back to q" << before.quality << " in " << rec << " s");
    CHECK(rec <= 5.0);
}

TEST_CASE("net adaptive: starting on a 2000 kbit/s link, settled within 5 s") {
    Sim sim(AdaptiveConfig{}, 2e6);
    sim.runUntil(25 * kSec);
    checkSettled(sim, 2e6, 5 * kSec, 25 * kSec, "cold start, link 2000 kbit/s", 0.45, 1.1);
    CHECK(sim.quality_changes <= 20);
}

TEST_CASE("net adaptive: no peer reports, zero RTT, empty windows and absurd numbers") {
    AdaptiveQuality aq(AdaptiveConfig{.max_kbps = 2000});
    StreamSettings first = aq.current().settings;
    LinkReport quiet{.now_us = 250'000, .window_us = 250'000, .bytes_sent = 50'000};
    for (int i = 1; i <= 40; ++i) {  // the peer never reports, RTT unknown: hold, no drift
        quiet.now_us = uint64_t(i) * 250'000;
        aq.update(quiet);
    }
    CHECK(aq.current().settings == first);
    CHECK(aq.current().reason.find("no peer feedback") == 0);
    CHECK(aq.current().pacing_bytes_per_second == 2000 * 1000 / 8);
    CHECK(aq.update(LinkReport{.now_us = 11'000'000}).reason.find("empty window") == 0);

    LinkReport huge{.now_us = 12'000'000,
                    .window_us = 1,
                    .bytes_sent = UINT64_MAX,
                    .frames_sent = UINT32_MAX,
                    .frames_offered = UINT32_MAX,
                    .slices_sent = UINT32_MAX,
                    .slices_received = UINT32_MAX,
                    .slices_lost = UINT32_MAX,
                    .rtt_us = UINT32_MAX,
                    .pacer_oldest_wait_us = UINT32_MAX,
                    .pacer_superseded = UINT64_MAX,
                    .mean_bytes_per_frame = 1e300};
    for (int i = 0; i < 20; ++i) {
        huge.now_us += 250'000;
        const QualityDecision& d = aq.update(huge);
        CHECK(d.settings.quality >= 40);
        CHECK(d.settings.quality <= 90);
        CHECK(d.settings.scale >= 0.5);
        CHECK(d.settings.scale <= 1.0);
        CHECK(d.settings.fps_cap >= 10);
        CHECK(d.settings.fps_cap <= 60);
        CHECK(d.pacing_bytes_per_second >= 200 * 1000 / 8);   // min_kbps
        CHECK(d.pacing_bytes_per_second <= 2000 * 1000 / 8);  // the cap
    }
    // Half the slices lost, every window: down to the floor, never below the config.
    AdaptiveQuality lossy;
    LinkReport bad{.window_us = 250'000,
                   .bytes_sent = 125'000,
                   .frames_sent = 15,
                   .frames_offered = 15,
                   .slices_received = 50,
                   .slices_lost = 50,
                   .mean_bytes_per_frame = 8000};
    for (int i = 1; i <= 80; ++i) {
        bad.now_us = uint64_t(i) * 250'000;
        lossy.update(bad);
    }
    CHECK(lossy.current().settings == StreamSettings{40, 0.5, 10});
    CHECK(lossy.current().deliverable_bps >= 200'000);
    CHECK(lossy.current().reason.find("congested") == 0);
}

TEST_CASE("net adaptive: a few percent loss above a known capacity does not raise it") {
    // Reports without a simulator: what a netns tbf looked like once its queue stood full
    // for longer than the RTT minimum's memory (8 s): the RTT flat, 4 % of the slices lost
    // (under the 5 % that counts as congestion), 4 % more sent than the link carries.
    AdaptiveQuality aq;
    const uint64_t window = 250'000;
    uint64_t now = 0;
    auto report = [&](double sent_bps, uint32_t received, uint32_t lost) {
        now += window;
        LinkReport r{.now_us = now,
                     .window_us = window,
                     .bytes_sent = uint64_t(sent_bps / 8 * 0.25),
                     .frames_sent = 8,
                     .frames_offered = 8,
                     .slices_sent = received + lost,
                     .slices_received = received,
                     .slices_lost = lost,
                     .rtt_us = 20'000,
                     .mean_bytes_per_frame = sent_bps / 8 / 32};
        return aq.update(r);
    };
    for (int i = 0; i < 8; ++i) report(4e6, 100, 0);
    CHECK(report(4e6, 75, 25).reason.find("congested") == 0);  // capacity 3 Mbit/s learnt
    for (int i = 0; i < 60; ++i) report(3.12e6, 96, 4);
    const double stuck = double(aq.current().deliverable_bps);
    MESSAGE("after 15 s at 3.12 Mbit/s sent, 4 % lost, over a 3 Mbit/s capacity: estimate "
            << stuck / 1e6 << " Mbit/s");
    CHECK(stuck <= 3.0e6 * 1.001);  // what got through (3.0), not what was sent (3.12)
    // A percent of loss (Wi-Fi) above the capacity is evidence the link carries more.
    for (int i = 0; i < 20; ++i) report(3.4e6, 99, 1);
    const double grown = double(aq.current().deliverable_bps);
    MESSAGE("then 5 s at 3.4 Mbit/s sent, 1 % lost: estimate " << grown / 1e6 << " Mbit/s");
    CHECK(grown >= 3.3e6);
    CHECK(grown <= 3.4e6);
}
