// ClockSync: NTP-style estimate of the responder's clock relative to ours from Ping/Pong
// timestamps, so per-stage latencies can be put on one time line (DESIGN §4, ± RTT/2).
// PingTracker: which Pings we sent and are still waiting for, so that only a Pong that
// answers one of them (same id, same t0 echoed, not expired) becomes a clock sample.
// Contract: value types fed by their owner (one thread); no clock reads (timestamps are
// passed in), no locks. Offsets are "their clock minus ours" in microseconds. Stamps are
// u64 on each side's own monotonic clock; every computation here is defined for any u64
// (a peer controls t1/t2): a sample whose figures do not fit an int64 is refused.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "net/Messages.h"

namespace lantern::net {

struct ClockSample {
    int64_t offset_us = 0;  // responder clock - our clock
    int64_t rtt_us = 0;     // round trip without the responder's own processing time
};

// a - b of two stamps of one clock, modulo 2^64 (well defined in C++20): exact whenever
// the true difference fits an int64, never undefined behaviour when it does not.
inline int64_t wrappingDiff(uint64_t a, uint64_t b) {
    return int64_t(a - b);
}

// a - b when it fits an int64, nothing otherwise.
std::optional<int64_t> exactDiff(uint64_t a, uint64_t b);

// One exchange: t0 our send, t1 their receive, t2 their send, t3 our receive. Nothing when
// the stamps cannot be (their processing or the round trip negative) or the offset or RTT
// would not fit an int64. RTT = (t3 - t0) - (t2 - t1); offset = (t1 - t0) - RTT / 2, which
// is NTP's ((t1 - t0) + (t2 - t3)) / 2 without a sum that could overflow.
std::optional<ClockSample> clockSample(uint64_t t0, uint64_t t1, uint64_t t2, uint64_t t3);

// Keeps the last kWindow valid samples and trusts the one with the smallest RTT: its
// queueing delay was least, so its asymmetry (the only error term) is bounded tightest.
class ClockSync {
public:
    static constexpr size_t kWindow = 16;

    // False (and ignored) when clockSample() refuses the stamps.
    bool addSample(uint64_t t0, uint64_t t1, uint64_t t2, uint64_t t3) {
        const auto s = clockSample(t0, t1, t2, t3);
        if (!s) return false;
        m_samples[m_next] = *s;
        m_next = (m_next + 1) % kWindow;
        if (m_count < kWindow) ++m_count;
        return true;
    }

    // The smallest-RTT sample of the window, or nothing before the first valid one.
    std::optional<ClockSample> best() const {
        if (m_count == 0) return std::nullopt;
        ClockSample b = m_samples[0];
        for (size_t i = 1; i < m_count; ++i)
            if (m_samples[i].rtt_us < b.rtt_us) b = m_samples[i];
        return b;
    }

    // Our timestamp on the responder's clock (unchanged before the first sample); wraps
    // modulo 2^64 like the clocks themselves instead of overflowing.
    int64_t toRemote(int64_t local_us) const {
        auto b = best();
        return b ? int64_t(uint64_t(local_us) + uint64_t(b->offset_us)) : local_us;
    }

    size_t sampleCount() const { return m_count; }

private:
    std::array<ClockSample, kWindow> m_samples{};
    size_t m_next = 0;
    size_t m_count = 0;
};

// The Pings in flight to one remote. A Pong is accepted once, only for a Ping we sent
// (id and t0 both match), and only within kExpiryUs of sending it; at most kMaxOutstanding
// are remembered (the oldest is forgotten first), so a silent remote costs nothing.
class PingTracker {
public:
    static constexpr size_t kMaxOutstanding = 16;     // 4 s of pings at 4 Hz
    static constexpr uint64_t kExpiryUs = 5'000'000;  // an RTT this long is useless anyway

    // The next Ping to send at `now_us`, remembered until answered or expired.
    Ping issue(uint64_t now_us);
    // True when `pong` answers an outstanding Ping (which is then forgotten).
    bool match(const Pong& pong, uint64_t now_us);
    size_t outstanding() const { return m_count; }
    uint64_t refused() const { return m_refused; }

private:
    void expire(uint64_t now_us);
    void eraseAt(size_t i);

    struct Sent {
        uint32_t id = 0;
        uint64_t t0_us = 0;
    };
    std::array<Sent, kMaxOutstanding> m_sent{};  // oldest first
    size_t m_count = 0;
    uint32_t m_next_id = 1;
    uint64_t m_refused = 0;
};

}  // namespace lantern::net
