// ClockSync: NTP-style estimate of the responder's clock relative to ours from Ping/Pong
// timestamps, so per-stage latencies can be put on one time line (DESIGN §4, ± RTT/2).
// Contract: a value type fed by its owner (the net thread); no clock reads (timestamps
// are passed in), no locks. Offsets are "their clock minus ours" in microseconds.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace lantern::net {

struct ClockSample {
    int64_t offset_us = 0;  // responder clock - our clock
    int64_t rtt_us = 0;     // round trip without the responder's own processing time
};

// Keeps the last kWindow valid samples and trusts the one with the smallest RTT: its
// queueing delay was least, so its asymmetry (the only error term) is bounded tightest.
class ClockSync {
public:
    static constexpr size_t kWindow = 16;

    // t0: our send, t1: their receive, t2: their send, t3: our receive. A sample whose
    // timestamps cannot be (their processing or the round trip negative) is ignored.
    bool addSample(uint64_t t0, uint64_t t1, uint64_t t2, uint64_t t3) {
        auto s0 = int64_t(t0), s1 = int64_t(t1), s2 = int64_t(t2), s3 = int64_t(t3);
        if (s2 < s1 || s3 < s0) return false;
        ClockSample s{((s1 - s0) + (s2 - s3)) / 2, (s3 - s0) - (s2 - s1)};
        if (s.rtt_us < 0) return false;
        m_samples[m_next] = s;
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

    // Our timestamp on the responder's clock (unchanged before the first sample).
    int64_t toRemote(int64_t local_us) const {
        auto b = best();
        return b ? local_us + b->offset_us : local_us;
    }

    size_t sampleCount() const { return m_count; }

private:
    std::array<ClockSample, kWindow> m_samples{};
    size_t m_next = 0;
    size_t m_count = 0;
};

}  // namespace lantern::net
