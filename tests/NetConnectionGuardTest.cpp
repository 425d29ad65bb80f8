// net/ConnectionGuard on a fake clock: the Hello deadline, the per-address cap on silent
// connections (with its grace for peers that connect together), the malformed-packet
// limit, and that admitted or closed connections are left alone.
#include <doctest/doctest.h>

#include "net/ConnectionGuard.h"

using namespace lantern::net;

namespace {

bool kicked(const std::vector<Kick>& kicks, PeerId peer, const char* needle) {
    for (const Kick& k : kicks)
        if (k.peer == peer) return k.reason.find(needle) != std::string::npos;
    return false;
}

}  // namespace

TEST_CASE(
    "net connection guard: no Hello within the deadline is cut once and admitted peers stay") {
    ConnectionGuard g;
    g.connected(1, "10.0.0.1:5000", 0);
    g.connected(2, "10.0.0.2:5000", 0);
    g.admitted(2);
    CHECK(g.sweep(kHandshakeDeadlineUs - 1).empty());
    const auto kicks = g.sweep(kHandshakeDeadlineUs);
    REQUIRE(kicks.size() == 1);
    CHECK(kicked(kicks, 1, "no Hello within 3000 ms"));
    CHECK(g.isClosing(1));
    CHECK(!g.isClosing(2));
    CHECK(g.sweep(kHandshakeDeadlineUs * 10).empty());  // each kick once; 2 is admitted
    g.closed(1);
    CHECK(!g.isClosing(1));
    CHECK(g.unadmitted() == 0);
}

TEST_CASE("net connection guard: one address keeps at most two silent connections") {
    ConnectionGuard g;
    // Four from one machine at once, as `lantern demo` starts its peers: inside the grace
    // nobody is silent yet, so nothing happens.
    for (PeerId p = 1; p <= 4; ++p) g.connected(p, "127.0.0.1:" + std::to_string(4000 + p), 1000);
    g.connected(9, "127.0.0.9:4000", 1000);  // another address: its own count
    CHECK(g.sweep(1000 + kUnadmittedGraceUs - 1).empty());
    g.admitted(2);  // its Hello came in time
    auto kicks = g.sweep(1000 + kUnadmittedGraceUs);
    // 1 and 3 are the two oldest silent ones of 127.0.0.1 and keep their place; 4 goes.
    REQUIRE(kicks.size() == 1);
    CHECK(kicked(kicks, 4, "more than 2 connections from 127.0.0.1 without a Hello"));
    // A new one from that address after the grace: over the cap as soon as it is silent.
    g.connected(5, "127.0.0.1:4005", 600'000);
    CHECK(g.sweep(600'000 + kUnadmittedGraceUs - 1).empty());
    kicks = g.sweep(600'000 + kUnadmittedGraceUs);
    REQUIRE(kicks.size() == 1);
    CHECK(kicks[0].peer == 5);
    // Closing ones do not count: after 1 is refused, one more silent one fits.
    g.closing(1);
    g.connected(6, "127.0.0.1:4006", 1'200'000);
    CHECK(g.sweep(1'200'000 + kUnadmittedGraceUs).empty());
    CHECK(g.unadmitted() == 3);  // 3, 6 and 127.0.0.9's
}

TEST_CASE(
    "net connection guard: more malformed packets than the limit within a second cut the peer") {
    ConnectionGuard g;
    g.connected(7, "10.0.0.7:1", 0);
    g.admitted(7);
    // At the limit within one second: fine; a new second starts a new count.
    for (uint32_t i = 0; i < kMaxMalformedPerSecond; ++i) CHECK(!g.malformed(7, 10 + i));
    for (uint32_t i = 0; i < kMaxMalformedPerSecond; ++i) CHECK(!g.malformed(7, 1'000'010 + i));
    const auto k = g.malformed(7, 1'000'010 + kMaxMalformedPerSecond);
    REQUIRE(k);
    CHECK(k->peer == 7);
    CHECK(k->reason == "251 malformed packets within 1 s (limit 250/s)");
    CHECK(g.isClosing(7));
    CHECK(!g.malformed(7, 1'000'900));  // cut once
    CHECK(!g.malformed(99, 0));         // unknown connections are not tracked
}
