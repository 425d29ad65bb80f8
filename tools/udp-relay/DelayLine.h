// DelayLine: one direction of the UDP relay (tools/udp-relay). Datagrams go in with the
// time they arrived and come out, whole, after a delay drawn uniformly from
// [delay - jitter, delay + jitter] (like netem's jitter, so with jitter they may be
// reordered, unless `keep_order`), from a seeded generator: the same seed gives the same
// delays. Bounded: at most `max_datagrams` and `max_bytes` held; a datagram over either
// bound is dropped and counted, never queued.
//
// Contract: a value type, pure logic, no clock (times are passed in), one thread.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lantern::relay {

struct DelayConfig {
    uint32_t delay_us = 0;
    uint32_t jitter_us = 0;
    bool keep_order = false;
    size_t max_datagrams = 4096;
    size_t max_bytes = 8u << 20;
    uint64_t seed = 1;
};

struct Held {
    uint64_t release_us = 0;
    uint64_t arrived_us = 0;
    uint64_t sequence = 0;  // arrival order, to break ties and to count reordering
    uint32_t client = 0;    // which client slot the datagram belongs to
    std::vector<uint8_t> bytes;
};

struct DelayStats {
    uint64_t received = 0, forwarded = 0, dropped_full = 0, reordered = 0;
    uint64_t held_min_us = UINT64_MAX, held_max_us = 0, held_sum_us = 0;
};

class DelayLine {
public:
    explicit DelayLine(DelayConfig config)
        : m_config(config), m_state(config.seed ^ 0x9e3779b97f4a7c15ull) {}

    // Queues a datagram arrived at `now_us`; false (and counted) when over a bound.
    bool push(uint64_t now_us, uint32_t client, const uint8_t* data, size_t size) {
        ++m_stats.received;
        if (m_heap.size() >= m_config.max_datagrams || m_bytes + size > m_config.max_bytes) {
            ++m_stats.dropped_full;
            return false;
        }
        uint64_t release = now_us + drawDelayUs();
        if (m_config.keep_order) release = std::max(release, m_last_release_us);
        m_last_release_us = std::max(m_last_release_us, release);
        m_heap.push_back(Held{release, now_us, m_next_sequence++, client,
                              std::vector<uint8_t>(data, data + size)});
        std::push_heap(m_heap.begin(), m_heap.end(), Later{});
        m_bytes += size;
        return true;
    }

    bool empty() const { return m_heap.empty(); }
    // When the next datagram is due (only when !empty()).
    uint64_t nextReleaseUs() const { return m_heap.front().release_us; }

    // Takes the next datagram if it is due at `now_us`.
    bool popDue(uint64_t now_us, Held& out) {
        if (m_heap.empty() || m_heap.front().release_us > now_us) return false;
        std::pop_heap(m_heap.begin(), m_heap.end(), Later{});
        out = std::move(m_heap.back());
        m_heap.pop_back();
        m_bytes -= out.bytes.size();
        ++m_stats.forwarded;
        if (out.sequence < m_last_out_sequence) ++m_stats.reordered;
        m_last_out_sequence = std::max(m_last_out_sequence, out.sequence);
        const uint64_t held = now_us - out.arrived_us;
        m_stats.held_min_us = std::min(m_stats.held_min_us, held);
        m_stats.held_max_us = std::max(m_stats.held_max_us, held);
        m_stats.held_sum_us += held;
        return true;
    }

    const DelayStats& stats() const { return m_stats; }

private:
    // splitmix64: tiny, seeded, the same sequence on every platform.
    uint64_t next() {
        uint64_t z = (m_state += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    uint64_t drawDelayUs() {
        if (m_config.jitter_us == 0) return m_config.delay_us;
        const uint64_t span = 2ull * m_config.jitter_us + 1;
        const int64_t offset = int64_t(next() % span) - int64_t(m_config.jitter_us);
        return uint64_t(std::max<int64_t>(0, int64_t(m_config.delay_us) + offset));
    }

    struct Later {
        bool operator()(const Held& a, const Held& b) const {
            return a.release_us != b.release_us ? a.release_us > b.release_us
                                                : a.sequence > b.sequence;
        }
    };

    DelayConfig m_config;
    uint64_t m_state;
    std::vector<Held> m_heap;  // a min-heap on (release_us, sequence)
    size_t m_bytes = 0;
    uint64_t m_next_sequence = 0;
    uint64_t m_last_out_sequence = 0;
    uint64_t m_last_release_us = 0;
    DelayStats m_stats;
};

}  // namespace lantern::relay
