// Pacer (net/Pacer.h) on simulated time: the token bucket bound, FIFO order, latest frame
// wins, the byte bound, rate changes and the arithmetic at extreme values. No sockets.
#include <doctest/doctest.h>

#include <limits>

#include "net/Pacer.h"
#include "net/Wire.h"

using namespace lantern::net;

namespace {

PacedPacket slice(uint64_t key, size_t size = 1100, uint8_t tag = 0) {
    return {std::vector<uint8_t>(size, tag), key, 0};
}

size_t wireBytes(const std::vector<PacedPacket>& v) {
    size_t n = 0;
    for (const PacedPacket& p : v) n += p.bytes.size() + kPacketOverheadBytes;
    return n;
}

}  // namespace

TEST_CASE("net pacer: unpaced hands packets straight back") {
    Pacer pacer;
    PacedPacket p = slice(1);
    CHECK(pacer.push(std::move(p), 0));
    CHECK(p.bytes.size() == 1100);  // not taken: the caller sends it
    CHECK(pacer.queuedPackets() == 0);
    CHECK(pacer.nextDueUs(0) == std::numeric_limits<uint64_t>::max());
}

TEST_CASE("net pacer: released bytes never exceed rate x time + burst, in order") {
    Pacer pacer;
    const uint64_t rate = 250'000;  // 2 Mbit/s
    pacer.setRate(rate, 1'000'000);
    CHECK(pacer.burstBytes() == kPacerMinBurstBytes);  // 4 ms of 250 kB/s is only 1000 B
    for (uint8_t i = 0; i < 200; ++i) CHECK_FALSE(pacer.push(slice(1, 1100, i), 1'000'000));
    std::vector<PacedPacket> out;
    uint64_t released = 0;
    uint8_t next_tag = 0;
    for (uint64_t t = 1'000'000; t <= 1'500'000; t += 700) {  // an uneven service loop
        out.clear();
        pacer.release(t, out);
        for (const PacedPacket& p : out) CHECK(p.bytes[0] == next_tag++);
        released += wireBytes(out);
        CHECK(released <= rate * (t - 1'000'000) / 1'000'000 + pacer.burstBytes());
    }
    // And it keeps up: within one packet of the bound after 0.5 s.
    CHECK(released + 1100 + kPacketOverheadBytes >= rate / 2 + pacer.burstBytes());
    CHECK(pacer.counters().superseded == 0);
}

TEST_CASE("net pacer: a sealed link's packets pay for the AEAD counter and tag") {
    // Same queue, same rate, same time: the sealed pacer charges 24 bytes more a packet,
    // so over 1 s it lets out fewer slices, each within its own wire-byte bound.
    Pacer open_pacer, sealed_pacer(kDefaultPacingQueueBytes, kAeadOverheadBytes);
    CHECK(sealed_pacer.overheadBytes() == kPacketOverheadBytes + kAeadOverheadBytes);
    const uint64_t rate = 100'000;
    uint64_t released[2] = {0, 0};
    Pacer* pacers[2] = {&open_pacer, &sealed_pacer};
    for (int k = 0; k < 2; ++k) {
        pacers[k]->setRate(rate, 0);
        for (int i = 0; i < 200; ++i) pacers[k]->push(slice(1, 1100), 0);
        std::vector<PacedPacket> out;
        for (uint64_t t = 0; t <= 1'000'000; t += 1000) pacers[k]->release(t, out);
        released[k] = out.size();
        CHECK(out.size() * (1100 + pacers[k]->overheadBytes()) <=
              rate + pacers[k]->burstBytes());
    }
    CHECK(released[1] < released[0]);
}

TEST_CASE("net pacer: nextDueUs says when the head packet may leave") {
    Pacer pacer;
    pacer.setRate(100'000, 0);  // 0.1 B/µs
    std::vector<PacedPacket> out;
    for (int i = 0; i < 3; ++i) pacer.push(slice(1, 1000), 0);
    pacer.release(0, out);
    CHECK(out.size() == 2);  // the 2400 B burst holds two 1044 B packets
    uint64_t due = pacer.nextDueUs(0);
    CHECK(due == (1044 - (2400 - 2088)) * 10);  // the missing tokens at 0.1 B/µs
    out.clear();
    pacer.release(due - 1, out);
    CHECK(out.empty());
    pacer.release(due, out);
    CHECK(out.size() == 1);
}

TEST_CASE("net pacer: a newer frame supersedes waiting slices of older frames") {
    Pacer pacer;
    pacer.setRate(100'000, 0);
    std::vector<PacedPacket> out;
    for (int i = 0; i < 10; ++i) pacer.push(slice(5), 0);
    pacer.release(0, out);
    REQUIRE(out.size() == 2);
    CHECK(pacer.queuedPackets() == 8);
    pacer.push(slice(0, 50), 10);  // unkeyed: neither supersedes nor is superseded
    pacer.push(slice(6), 20);
    CHECK(pacer.counters().superseded == 8);
    CHECK(pacer.queuedPackets() == 2);
    CHECK(pacer.oldestWaitUs(30) == 20);  // the unkeyed one, queued at 10
    pacer.push(slice(4), 30);             // older than a waiting frame: stale on arrival
    CHECK(pacer.counters().superseded == 9);
    out.clear();
    pacer.release(10'000'000, out);
    REQUIRE(out.size() == 2);
    CHECK(out[0].frame_key == 0);
    CHECK(out[1].frame_key == 6);
}

TEST_CASE("net pacer: the byte bound drops new-first and counts overflow") {
    Pacer pacer(5000);
    pacer.setRate(1000, 0);
    std::vector<PacedPacket> out;
    pacer.release(0, out);
    for (int i = 0; i < 6; ++i) pacer.push(slice(1, 1000), 0);
    CHECK(pacer.queuedBytes() == 5000);
    CHECK(pacer.counters().overflow == 1);
    pacer.clear();
    CHECK(pacer.queuedBytes() == 0);
}

TEST_CASE("net pacer: rate changes, a clock stepping back, huge rates and times") {
    Pacer pacer;
    pacer.setRate(100'000, 1000);
    std::vector<PacedPacket> out;
    for (int i = 0; i < 4; ++i) pacer.push(slice(1), 1000);
    pacer.release(1000, out);
    CHECK(out.size() == 2);
    pacer.release(500, out);  // the clock stepped back: nothing earned, nothing lost
    CHECK(out.size() == 2);
    pacer.setRate(0, 600);  // unpaced again: everything waiting is due
    CHECK(pacer.nextDueUs(600) == 0);
    pacer.release(600, out);
    CHECK(out.size() == 4);

    pacer.setRate(std::numeric_limits<uint64_t>::max(), 0);
    CHECK(pacer.rate() == kMaxPacingBytesPerSecond);
    for (int i = 0; i < 100; ++i) pacer.push(slice(2), 0);
    out.clear();
    pacer.release(std::numeric_limits<uint64_t>::max(), out);  // no overflow in the refill
    CHECK(out.size() == 100);
}

TEST_CASE("net pacer: padding fills only an empty queue, at its own rate, as Padding messages") {
    Pacer pacer;
    pacer.setRate(1'000'000, 0);   // 8 Mbit/s for frames
    pacer.setPadding(125'000, 0);  // 1 Mbit/s of filler
    std::vector<PacedPacket> out;
    // A frame waiting: nothing but its slices leaves, however long it waits for tokens.
    for (int i = 0; i < 40; ++i) pacer.push(slice(1), 0);
    uint64_t t = 0;
    size_t frame_packets = 0, pad_bytes = 0;
    while (pacer.queuedPackets() > 0) {
        t += 1000;
        out.clear();
        pacer.release(t, out);
        bool padded = false;
        for (const PacedPacket& p : out) {
            if (p.padding) {  // only after the queue's last slice left
                padded = true;
                pad_bytes += p.bytes.size() + kPacketOverheadBytes;
                continue;
            }
            CHECK_FALSE(padded);
            ++frame_packets;
        }
        if (padded) CHECK(pacer.queuedPackets() == 0);
    }
    CHECK(frame_packets == 40);
    const uint64_t drained_at = t;
    // The queue empty: filler at ~1 Mbit/s (its bucket fills from when it was asked for,
    // capped at its burst), every packet a valid Padding of zeros.
    for (t = drained_at + 1000; t <= drained_at + 2'000'000; t += 1000) {
        out.clear();
        pacer.release(t, out);
        for (const PacedPacket& p : out) {
            REQUIRE(p.padding);
            CHECK(p.frame_key == 0);
            Decoded d = decode(p.bytes, Direction::HostToPeer, Channel::Frames);
            REQUIRE_MESSAGE(d.ok, d.error);
            CHECK(d.type == MessageType::Padding);
            pad_bytes += p.bytes.size() + kPacketOverheadBytes;
        }
    }
    CHECK(double(pad_bytes) <= 125'000 * 2.0 + 2 * kPacerMinBurstBytes + 1200);
    CHECK(double(pad_bytes) >= 125'000 * 2.0 * 0.9);
    CHECK(pacer.counters().padding_packets > 0);
    CHECK(pacer.counters().padding_bytes +
              pacer.counters().padding_packets * kPacketOverheadBytes ==
          pad_bytes);
    CHECK(pacer.counters().superseded == 0);
    // Off again: nothing more.
    pacer.setPadding(0, t);
    out.clear();
    pacer.release(t + 500'000, out);
    CHECK(out.empty());
}
