// Pacer: one peer's frame-channel token bucket and pacing queue (DESIGN §5: the host paces
// frame sends per peer itself; ENet's throttle is neutralised in Transport.cpp).
//
// Contract: a value type with no I/O, no locks and no clock of its own: every call is
// given `now_us` (the NetThread's injected clock). NetThread owns one per connected peer
// and calls it under its peer lock; tests drive it directly with simulated time.
// Policy: rate 0 = unpaced (push() hands the packet straight back for sending). Paced:
// packets wait in FIFO order and leave as tokens allow (each costs its bytes plus
// overheadBytes(): ENet + IPv4/UDP headers and, on a sealed link, the AEAD counter and tag —
// roughly what it occupies on the wire). Latest frame wins: a packet
// of a newer frame_key drops every waiting packet of an older key (superseded), and a
// packet older than one already waiting is superseded on arrival. The queue is bounded in
// bytes; a packet that does not fit is dropped new-first (overflow), so the frame already
// waiting stays contiguous.
// Padding (setPadding): while no packet waits, the pacer adds Padding messages at that rate
// on a bucket of its own, so a probe of the link never delays a frame in this queue.
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "net/Messages.h"

namespace lantern::net {

// ENet's unsequenced header (16) and IPv4 + UDP (28): what a slice costs beyond its bytes.
inline constexpr size_t kPacketOverheadBytes = kEnetOverheadBytes + 28;
// Burst: ~4 ms of rate so a 1 kHz loop can keep up, but never below two full datagrams.
inline constexpr uint64_t kPacerBurstUs = 4000;
inline constexpr uint64_t kPacerMinBurstBytes = 2 * kDatagramBytes;
// Above 100 GB/s nothing could be paced anyway; clamping keeps the µs arithmetic in range.
inline constexpr uint64_t kMaxPacingBytesPerSecond = 100'000'000'000ull;
inline constexpr size_t kDefaultPacingQueueBytes = 256 * 1024;

struct PacedPacket {
    std::vector<uint8_t> bytes;
    uint64_t frame_key = 0;   // 0: not keyed (never supersedes, never superseded)
    uint64_t enqueue_us = 0;  // when it entered the pacing queue
    bool padding = false;     // a Padding message made by the pacer (not a frame's)
};

struct PacerCounters {
    uint64_t superseded = 0;     // waiting packets dropped by a newer frame (or arriving stale)
    uint64_t overflow = 0;       // packets dropped because the queue's byte bound was reached
    uint64_t padding_bytes = 0;  // Padding messages released (their framed bytes)
    uint64_t padding_packets = 0;
};

class Pacer {
public:
    // `sealed_overhead_bytes`: what a link's sealing adds to every packet on the wire
    // (kAeadOverheadBytes on a PIN session, 0 when open), so the bucket pays for it too.
    explicit Pacer(size_t max_queue_bytes = kDefaultPacingQueueBytes,
                   size_t sealed_overhead_bytes = 0)
        : m_max_queue_bytes(max_queue_bytes),
          m_overhead_bytes(kPacketOverheadBytes + sealed_overhead_bytes) {}
    // Bytes each packet is charged beyond its payload (kPacketOverheadBytes + sealing).
    size_t overheadBytes() const { return m_overhead_bytes; }

    // 0 = unpaced: anything waiting becomes due at once. A new rate keeps the tokens
    // already earned, capped at the new burst; going from unpaced to paced starts full.
    void setRate(uint64_t bytes_per_second, uint64_t now_us);
    uint64_t rate() const { return m_rate; }
    uint64_t burstBytes() const;

    // Padding filler in bytes/s (0 = none, the default), released only while the queue is
    // empty. Its bucket starts empty, so padding begins a burst after it is asked for.
    void setPadding(uint64_t bytes_per_second, uint64_t now_us);
    uint64_t padding() const { return m_pad_rate; }

    // Unpaced: true, and the caller sends `p` now. Paced: false; `p` was queued or dropped.
    bool push(PacedPacket&& p, uint64_t now_us);
    // Appends every packet whose turn has come (FIFO, as tokens allow) to `out`.
    void release(uint64_t now_us, std::vector<PacedPacket>& out);
    // µs until the head packet may leave (0: now or nothing waiting is paced; UINT64_MAX:
    // nothing waiting).
    uint64_t nextDueUs(uint64_t now_us) const;

    size_t queuedBytes() const { return m_queued_bytes; }
    size_t queuedPackets() const { return m_queue.size(); }
    uint64_t oldestWaitUs(uint64_t now_us) const;
    const PacerCounters& counters() const { return m_counters; }
    // Drops everything waiting (uncounted: the peer is going away).
    void clear();
    // For keeping totals of pacers that are gone.
    void addCounters(const PacerCounters& c) {
        m_counters.superseded += c.superseded;
        m_counters.overflow += c.overflow;
        m_counters.padding_bytes += c.padding_bytes;
        m_counters.padding_packets += c.padding_packets;
    }

private:
    void refill(uint64_t now_us);
    uint64_t costMicro(const PacedPacket& p) const;
    void releasePadding(uint64_t now_us, std::vector<PacedPacket>& out);

    uint64_t m_rate = 0;
    // Tokens in byte·µs/s units (bytes × 1e6), so refills need no division and lose nothing.
    uint64_t m_tokens_micro = 0;
    uint64_t m_last_us = 0;
    std::deque<PacedPacket> m_queue;
    size_t m_queued_bytes = 0;
    size_t m_max_queue_bytes;
    size_t m_overhead_bytes;
    PacerCounters m_counters;
    uint64_t m_pad_rate = 0;
    uint64_t m_pad_tokens_micro = 0;
    uint64_t m_pad_last_us = 0;
    std::vector<uint8_t> m_pad_packet;  // one encoded Padding message, made once
};

}  // namespace lantern::net
