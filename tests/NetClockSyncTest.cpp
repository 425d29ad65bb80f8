// ClockSync: the NTP-style estimate recovers an injected clock skew within RTT/2 with the
// right sign, prefers the least-delayed sample, and ignores impossible timestamps.
#include <doctest/doctest.h>

#include <cstdlib>
#include <random>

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
