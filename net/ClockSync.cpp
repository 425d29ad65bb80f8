// ClockSync.cpp: the overflow-free sample arithmetic and the Ping bookkeeping. See
// ClockSync.h for the contract.
#include "net/ClockSync.h"

#include <limits>

namespace lantern::net {

namespace {
constexpr uint64_t kInt64Max = uint64_t(std::numeric_limits<int64_t>::max());
}  // namespace

std::optional<int64_t> exactDiff(uint64_t a, uint64_t b) {
    if (a >= b) {
        const uint64_t d = a - b;
        if (d > kInt64Max) return std::nullopt;
        return int64_t(d);
    }
    const uint64_t d = b - a;  // the magnitude of a negative difference
    if (d > kInt64Max + 1) return std::nullopt;
    return d == kInt64Max + 1 ? std::numeric_limits<int64_t>::min() : -int64_t(d);
}

std::optional<ClockSample> clockSample(uint64_t t0, uint64_t t1, uint64_t t2, uint64_t t3) {
    // Both spans are of one clock each and ordered, so the unsigned differences are exact.
    if (t2 < t1 || t3 < t0) return std::nullopt;
    const uint64_t local = t3 - t0;
    const uint64_t remote = t2 - t1;
    if (remote > local) return std::nullopt;  // busy longer than the whole round trip
    const uint64_t rtt = local - remote;
    if (rtt > kInt64Max) return std::nullopt;
    const auto there = exactDiff(t1, t0);  // the two clocks' difference plus the way out
    if (!there) return std::nullopt;
    const int64_t half = int64_t(rtt / 2);  // <= 2^62
    if (*there < std::numeric_limits<int64_t>::min() + half) return std::nullopt;
    return ClockSample{*there - half, int64_t(rtt)};
}

Ping PingTracker::issue(uint64_t now_us) {
    expire(now_us);
    if (m_count == kMaxOutstanding) eraseAt(0);
    const Ping ping{m_next_id++, now_us};
    m_sent[m_count++] = {ping.id, ping.t0_us};
    return ping;
}

bool PingTracker::match(const Pong& pong, uint64_t now_us) {
    expire(now_us);
    for (size_t i = 0; i < m_count; ++i) {
        if (m_sent[i].id == pong.id && m_sent[i].t0_us == pong.t0_us) {
            eraseAt(i);
            return true;
        }
    }
    ++m_refused;
    return false;
}

void PingTracker::expire(uint64_t now_us) {
    // Oldest first: stop at the first one still young. A clock that reads earlier than a
    // stamp (it cannot, it is ours) keeps the entry rather than wrapping into "expired".
    while (m_count > 0 && now_us >= m_sent[0].t0_us && now_us - m_sent[0].t0_us > kExpiryUs)
        eraseAt(0);
}

void PingTracker::eraseAt(size_t i) {
    for (size_t k = i + 1; k < m_count; ++k) m_sent[k - 1] = m_sent[k];
    --m_count;
}

}  // namespace lantern::net
