// ClockSync: the NTP-style estimate recovers an injected clock skew within RTT/2 with the
// right sign, prefers the least-delayed sample, ignores impossible timestamps, and stays
// exact (or refuses) near 2^63 and 2^64; PingTracker takes only Pongs of Pings sent.
#include <doctest/doctest.h>

#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "net/ClockSync.h"

using namespace lantern::net;

namespace {

// One ping/pong exchange: the host clock reads peer clock + skew.
struct Exchange {
    uint64_t t0, t1, t2, t3;
};

Exchange exchange(uint64_t peer_now, int64_t skew, uint64_t up, uint64_t host_busy, uint64_t down) {
    Exchange e{};
    e.t0 = peer_now;
    e.t1 = uint64_t(int64_t(peer_now + up) + skew);
    e.t2 = e.t1 + host_busy;
    e.t3 = peer_now + up + host_busy + down;
    return e;
}

}  // namespace

TEST_CASE("net clock sync: skew recovered within RTT/2 with the right sign") {
    for (int64_t skew : {int64_t(123456), int64_t(-123456), int64_t(0)}) {
        CAPTURE(skew);
        ClockSync sync;
        CHECK(!sync.best());
        // Strongly asymmetric: 9 ms up, 1 ms down, 0.5 ms on the host.
        Exchange e = exchange(10'000'000, skew, 9000, 500, 1000);
        REQUIRE(sync.addSample(e.t0, e.t1, e.t2, e.t3));
        auto b = sync.best();
        REQUIRE(b);
        CHECK(b->rtt_us == 10000);  // host processing is not network time
        CHECK(std::llabs(b->offset_us - skew) <= b->rtt_us / 2);
        if (skew != 0) CHECK((b->offset_us > 0) == (skew > 0));
        CHECK(sync.toRemote(10'000'000) == 10'000'000 + b->offset_us);
    }
}

TEST_CASE("net clock sync: the smallest-RTT sample of the window wins") {
    const int64_t skew = 123456;
    ClockSync sync;
    std::mt19937 rng(7);
    uint64_t now = 1'000'000;
    for (int i = 0; i < 12; ++i) {
        uint64_t up = 2000 + rng() % 20000, down = 500 + rng() % 3000;
        Exchange e = exchange(now, skew, up, 300, down);
        sync.addSample(e.t0, e.t1, e.t2, e.t3);
        now += 100'000;
    }
    // One nearly symmetric, fast exchange: the estimate snaps to it.
    Exchange fast = exchange(now, skew, 400, 300, 380);
    sync.addSample(fast.t0, fast.t1, fast.t2, fast.t3);
    auto b = sync.best();
    REQUIRE(b);
    CHECK(b->rtt_us == 780);
    CHECK(std::llabs(b->offset_us - skew) <= 10);

    // After kWindow newer samples it has aged out and a slower one is best again.
    for (size_t i = 0; i < ClockSync::kWindow; ++i) {
        now += 100'000;
        Exchange e = exchange(now, skew, 5000, 300, 4000);
        sync.addSample(e.t0, e.t1, e.t2, e.t3);
    }
    CHECK(sync.best()->rtt_us == 9000);
    CHECK(sync.sampleCount() == ClockSync::kWindow);
}

TEST_CASE("net clock sync: impossible samples are ignored") {
    ClockSync sync;
    CHECK(!sync.addSample(100, 200, 150, 300));  // host sent before it received
    CHECK(!sync.addSample(100, 200, 210, 50));   // we received before we sent
    CHECK(!sync.addSample(100, 200, 900, 150));  // host busy longer than the round trip
    CHECK(sync.sampleCount() == 0);
    CHECK(sync.toRemote(42) == 42);
}

TEST_CASE("net clock sync: stamps near 2^63 and 2^64 give exact figures or a refusal") {
    constexpr uint64_t k63 = uint64_t(1) << 63;
    constexpr uint64_t kMax = ~uint64_t(0);
    // Both clocks just below 2^63 and the remote's across it: the old int64 casts of these
    // were undefined (and wrong); the figures are still exact.
    {
        const uint64_t t0 = k63 - 5000, t1 = k63 + 2000, t2 = k63 + 2500, t3 = k63 - 3000;
        const auto s = clockSample(t0, t1, t2, t3);
        REQUIRE(s);
        CHECK(s->rtt_us == 1500);           // 2000 locally, 500 of it the responder's
        CHECK(s->offset_us == 7000 - 750);  // (t1 - t0) - rtt / 2
    }
    // Both clocks near 2^64, the remote behind ours by 10 s.
    {
        const uint64_t t0 = kMax - 20'000'000, t3 = t0 + 4000;
        const uint64_t t1 = t0 - 10'000'000 + 1000, t2 = t1 + 1000;
        const auto s = clockSample(t0, t1, t2, t3);
        REQUIRE(s);
        CHECK(s->rtt_us == 3000);
        CHECK(s->offset_us == -10'000'000 + 1000 - 1500);
        ClockSync sync;
        REQUIRE(sync.addSample(t0, t1, t2, t3));
        CHECK(sync.toRemote(int64_t(1000)) == 1000 + s->offset_us);
    }
    // A remote clock 2^64 - 1 ahead: its offset does not fit an int64, refused.
    CHECK(!clockSample(0, kMax - 10, kMax - 5, 100));
    CHECK(!clockSample(kMax - 100, 0, 0, kMax));  // offset -(2^64 - 100): refused too
    // A round trip of more than 2^63 µs: refused, not wrapped.
    CHECK(!clockSample(0, 10, 10, kMax));
    // The extremes of exactDiff.
    CHECK(exactDiff(k63 - 1, 0) == int64_t(k63 - 1));
    CHECK(!exactDiff(k63, 0));
    CHECK(exactDiff(0, k63) == std::numeric_limits<int64_t>::min());
    CHECK(!exactDiff(0, k63 + 1));
    CHECK(exactDiff(kMax, kMax - 7) == 7);
    CHECK(wrappingDiff(3, kMax) == 4);
    // toRemote wraps like the clocks instead of overflowing.
    ClockSync sync;
    REQUIRE(sync.addSample(100, 100 + 1000, 100 + 1000, 100));  // offset +1000, RTT 0
    CHECK(sync.toRemote(std::numeric_limits<int64_t>::max()) ==
          std::numeric_limits<int64_t>::min() + 999);
}

TEST_CASE("net ping tracker: a Pong without a Ping is refused and each Ping is answered once") {
    PingTracker pings;
    CHECK(!pings.match(Pong{1, 1000, 5, 6}, 2000));  // nothing was sent
    const Ping a = pings.issue(10'000);
    const Ping b = pings.issue(20'000);
    CHECK(a.id != b.id);
    CHECK(pings.outstanding() == 2);
    CHECK(!pings.match(Pong{a.id, a.t0_us + 1, 5, 6}, 21'000));  // t0 not echoed
    CHECK(!pings.match(Pong{b.id + 7, b.t0_us, 5, 6}, 21'000));  // an id never sent
    CHECK(pings.match(Pong{b.id, b.t0_us, 5, 6}, 21'000));
    CHECK(!pings.match(Pong{b.id, b.t0_us, 5, 6}, 21'000));  // a replay of that Pong
    CHECK(pings.match(Pong{a.id, a.t0_us, 5, 6}, 22'000));
    CHECK(pings.outstanding() == 0);
    CHECK(pings.refused() == 4);
    // Expired: answered too late.
    const Ping late = pings.issue(100'000);
    CHECK(!pings.match(Pong{late.id, late.t0_us, 5, 6}, 100'000 + PingTracker::kExpiryUs + 1));
    CHECK(pings.outstanding() == 0);
    // Bounded: past kMaxOutstanding the oldest is forgotten.
    std::vector<Ping> sent;
    for (size_t i = 0; i < PingTracker::kMaxOutstanding + 3; ++i)
        sent.push_back(pings.issue(200'000 + i));
    CHECK(pings.outstanding() == PingTracker::kMaxOutstanding);
    CHECK(!pings.match(Pong{sent[0].id, sent[0].t0_us, 5, 6}, 300'000));
    CHECK(pings.match(Pong{sent.back().id, sent.back().t0_us, 5, 6}, 300'000));
}
