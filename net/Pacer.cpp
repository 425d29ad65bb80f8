// Token bucket and pacing queue of one peer; see Pacer.h for the policy.
#include "net/Pacer.h"

#include "net/Wire.h"

#include <algorithm>
#include <limits>

namespace lantern::net {
namespace {

constexpr uint64_t kMicro = 1'000'000;
// Refills beyond a second add nothing (the burst is far smaller) and could overflow.
constexpr uint64_t kMaxRefillUs = kMicro;

}  // namespace

uint64_t Pacer::burstBytes() const {
    return std::max(m_rate * kPacerBurstUs / kMicro, kPacerMinBurstBytes);
}

void Pacer::setRate(uint64_t bytes_per_second, uint64_t now_us) {
    bytes_per_second = std::min(bytes_per_second, kMaxPacingBytesPerSecond);
    if (m_rate != 0) refill(now_us);
    bool was_unpaced = m_rate == 0;
    m_rate = bytes_per_second;
    m_last_us = now_us;
    uint64_t burst_micro = burstBytes() * kMicro;
    m_tokens_micro = was_unpaced ? burst_micro : std::min(m_tokens_micro, burst_micro);
}

void Pacer::refill(uint64_t now_us) {
    if (now_us <= m_last_us) return;  // a clock that stands still or steps back adds nothing
    uint64_t dt = std::min(now_us - m_last_us, kMaxRefillUs);
    m_last_us = now_us;
    m_tokens_micro = std::min(m_tokens_micro + m_rate * dt, burstBytes() * kMicro);
}

uint64_t Pacer::costMicro(const PacedPacket& p) const {
    return uint64_t(p.bytes.size() + m_overhead_bytes) * kMicro;
}

bool Pacer::push(PacedPacket&& p, uint64_t now_us) {
    if (m_rate == 0 && m_queue.empty()) return true;
    if (p.frame_key != 0) {
        // Latest frame wins: a slice of an older frame than one already waiting is stale;
        // a newer frame makes every waiting slice of older frames stale.
        for (const PacedPacket& q : m_queue) {
            if (q.frame_key > p.frame_key) {
                ++m_counters.superseded;
                return false;
            }
        }
        auto stale = [&](const PacedPacket& q) {
            return q.frame_key != 0 && q.frame_key < p.frame_key;
        };
        for (const PacedPacket& q : m_queue) {
            if (stale(q)) {
                ++m_counters.superseded;
                m_queued_bytes -= q.bytes.size();
            }
        }
        std::erase_if(m_queue, stale);
    }
    if (m_queued_bytes + p.bytes.size() > m_max_queue_bytes) {
        ++m_counters.overflow;
        return false;
    }
    p.enqueue_us = now_us;
    m_queued_bytes += p.bytes.size();
    m_queue.push_back(std::move(p));
    return false;
}

void Pacer::setPadding(uint64_t bytes_per_second, uint64_t now_us) {
    bytes_per_second = std::min(bytes_per_second, kMaxPacingBytesPerSecond);
    if (bytes_per_second != 0 && m_pad_rate == 0) {
        m_pad_tokens_micro = 0;
        m_pad_last_us = now_us;
    }
    m_pad_rate = bytes_per_second;
    if (m_pad_rate != 0 && m_pad_packet.empty())
        m_pad_packet = encode(Padding{std::vector<uint8_t>(kMaxPaddingFillerBytes, 0)});
}

void Pacer::releasePadding(uint64_t now_us, std::vector<PacedPacket>& out) {
    if (m_pad_rate == 0 || !m_queue.empty() || m_pad_packet.empty()) return;
    if (now_us > m_pad_last_us) {
        const uint64_t dt = std::min(now_us - m_pad_last_us, kMaxRefillUs);
        m_pad_last_us = now_us;
        const uint64_t burst = std::max(m_pad_rate * kPacerBurstUs / kMicro, kPacerMinBurstBytes);
        m_pad_tokens_micro = std::min(m_pad_tokens_micro + m_pad_rate * dt, burst * kMicro);
    }
    const uint64_t cost = uint64_t(m_pad_packet.size() + m_overhead_bytes) * kMicro;
    while (m_pad_tokens_micro >= cost) {
        m_pad_tokens_micro -= cost;
        out.push_back({m_pad_packet, 0, now_us, true});
        m_counters.padding_bytes += m_pad_packet.size();
        ++m_counters.padding_packets;
    }
}

void Pacer::release(uint64_t now_us, std::vector<PacedPacket>& out) {
    if (m_rate != 0) refill(now_us);
    uint64_t burst_micro = burstBytes() * kMicro;
    while (!m_queue.empty()) {
        uint64_t cost = costMicro(m_queue.front());
        if (m_rate != 0) {
            // A packet larger than the burst (never a slice) leaves on a full bucket.
            if (m_tokens_micro < std::min(cost, burst_micro)) break;
            m_tokens_micro -= std::min(cost, m_tokens_micro);
        }
        m_queued_bytes -= m_queue.front().bytes.size();
        out.push_back(std::move(m_queue.front()));
        m_queue.pop_front();
    }
    releasePadding(now_us, out);
}

uint64_t Pacer::nextDueUs(uint64_t now_us) const {
    if (m_queue.empty()) return std::numeric_limits<uint64_t>::max();
    if (m_rate == 0) return 0;
    uint64_t burst_micro = burstBytes() * kMicro;
    uint64_t dt = now_us > m_last_us ? std::min(now_us - m_last_us, kMaxRefillUs) : 0;
    uint64_t tokens = std::min(m_tokens_micro + m_rate * dt, burst_micro);
    uint64_t need = std::min(costMicro(m_queue.front()), burst_micro);
    if (tokens >= need) return 0;
    return (need - tokens + m_rate - 1) / m_rate;
}

uint64_t Pacer::oldestWaitUs(uint64_t now_us) const {
    if (m_queue.empty() || now_us < m_queue.front().enqueue_us) return 0;
    return now_us - m_queue.front().enqueue_us;
}

void Pacer::clear() {
    m_queue.clear();
    m_queued_bytes = 0;
}

}  // namespace lantern::net
