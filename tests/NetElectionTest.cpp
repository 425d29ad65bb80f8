// Election, one peer at a time: beacons are fed by hand on a fake clock, so each rule of
// PROTOCOL.md "Discovery and election" is pinned with its exact timing. Multi-peer runs
// with loss are in NetElectionSimTest.cpp.
#include <doctest/doctest.h>

#include <random>

#include "net/Election.h"

using namespace lantern::net;

namespace {

constexpr uint64_t kMs = 1000;
constexpr uint64_t kSelf = 500;

ElectionConfig config(uint64_t id = kSelf, uint32_t score = 50) {
    ElectionConfig c;
    c.session = "s";
    c.display_name = "me";
    c.machine_id = id;
    c.score = score;
    c.host_port = 47300;
    return c;
}

Beacon beaconOf(uint64_t id, uint32_t score, BeaconRole role, uint32_t term = 0,
                uint64_t following = 0) {
    Beacon b;
    b.session = "s";
    b.machine_id = id;
    b.score = score;
    b.role = role;
    b.term = role == BeaconRole::Host ? std::max<uint32_t>(term, 1) : term;
    b.host_port = role == BeaconRole::Host ? uint16_t(47000 + id % 100) : 0;
    b.following = role == BeaconRole::Peer ? (following ? following : 1) : 0;
    return b;
}

Ipv4Endpoint from(uint64_t id) {
    return {0x0A000000u + uint32_t(id), kDiscoveryPort};
}

BeaconResult hear(Election& e, const Beacon& b, uint64_t now) {
    return e.onBeacon(encodeBeacon(b), from(b.machine_id), now);
}

// Steps `e` every 10 ms from `start` to `end` while `feed` supplies beacons each time.
template <class Feed>
void run(Election& e, uint64_t start, uint64_t end, Feed feed) {
    for (uint64_t t = start; t <= end; t += 10 * kMs) {
        feed(t);
        e.step(t);
    }
}

// Every 500 ms from `phase`: a peer's beacon schedule.
bool due(uint64_t t, uint64_t phase = 0) {
    return t >= phase && (t - phase) % (500 * kMs) == 0;
}

}  // namespace

TEST_CASE("net Election: a peer that hears nobody hosts alone after the window") {
    Election e(config(), 1000);
    CHECK(e.decision().kind == DecisionKind::Discover);
    CHECK(e.discoveryProgress(1000) == 0.0f);
    CHECK(!e.step(1000 + 750 * kMs));
    CHECK(e.discoveryProgress(1000 + 750 * kMs) == doctest::Approx(0.5f));
    CHECK(!e.step(1000 + 1499 * kMs));
    CHECK(e.step(1000 + 1500 * kMs));
    const Decision& d = e.decision();
    CHECK(d.kind == DecisionKind::Host);
    CHECK(d.alone);
    CHECK(d.reason == DecisionReason::Alone);
    CHECK(d.term == 1);
    CHECK(d.generation == 1);
    CHECK(e.discoveryProgress(1000 + 1500 * kMs) == 1.0f);
    const Beacon b = e.beacon();
    CHECK(b.role == BeaconRole::Host);
    CHECK(b.host_port == 47300);
    CHECK(b.term == 1);
    CHECK(!encodeBeacon(b).empty());
    CHECK(!e.step(1000 + 9000 * kMs));  // nothing happens to a lone host
}

TEST_CASE("net Election: beacons go out twice a second, a claim at once") {
    ElectionConfig c = config();
    c.discovery_window_us = 1300 * kMs;  // the claim falls between two regular beacons
    Election e(c, 0);
    std::vector<std::pair<uint64_t, BeaconRole>> sent;
    for (uint64_t t = 0; t <= 2400 * kMs; t += 10 * kMs) {
        e.step(t);
        if (auto b = e.beaconDue(t)) sent.emplace_back(t / kMs, b->role);
    }
    const std::vector<std::pair<uint64_t, BeaconRole>> expected = {
        {0, BeaconRole::Discovering},    {500, BeaconRole::Discovering},
        {1000, BeaconRole::Discovering}, {1300, BeaconRole::Host},
        {1800, BeaconRole::Host},        {2300, BeaconRole::Host}};
    CHECK(sent == expected);
    CHECK(e.nextBeaconUs() == 2800 * kMs);
}

TEST_CASE("net Election: foreign session, other version, malformed and self echo are counted") {
    Election e(config(), 0);
    Beacon foreign = beaconOf(7, 999, BeaconRole::Host, 3);
    foreign.session = "other";
    BeaconResult r = hear(e, foreign, 10 * kMs);
    CHECK(r.verdict == BeaconVerdict::ForeignSession);
    CHECK(r.log);
    CHECK(r.error.find("session 'other'") != std::string::npos);

    const uint8_t other = uint8_t(kProtocolVersion + 1);
    std::vector<uint8_t> v2 = encodeBeacon(beaconOf(8, 999, BeaconRole::Host, 3));
    v2[4] = other;
    r = e.onBeacon(v2, from(8), 20 * kMs);
    CHECK(r.verdict == BeaconVerdict::OtherVersion);
    CHECK(!r.log);  // one log line a second at most
    CHECK(r.error.find("protocol version " + std::to_string(other) + " received") !=
          std::string::npos);

    const std::vector<uint8_t> junk = {'L', 'N', 'B', 'C', uint8_t(kProtocolVersion), 0, 1, 2, 3};
    CHECK(e.onBeacon(junk, from(9), 30 * kMs).verdict == BeaconVerdict::Malformed);
    Beacon zero_id = beaconOf(1, 1, BeaconRole::Electing);
    zero_id.machine_id = 0;
    CHECK(e.onBeacon(zero_id, from(9), 40 * kMs).verdict == BeaconVerdict::Malformed);
    CHECK(e.onBeacon(e.beacon(), from(kSelf), 50 * kMs).verdict == BeaconVerdict::SelfEcho);
    CHECK(e.onBeacon(encodeBeacon(e.beacon()), from(kSelf), 60 * kMs).verdict ==
          BeaconVerdict::SelfEcho);
    r = hear(e, foreign, 1100 * kMs);
    CHECK(r.log);  // a second later, worth a line again

    const ElectionCounters& n = e.counters();
    CHECK(n.foreign_session == 2);
    CHECK(n.other_version == 1);
    CHECK(n.last_other_version == other);
    CHECK(n.drops[DropReason::BadVersion] == 1);
    CHECK(n.drops[DropReason::Truncated] == 1);
    CHECK(n.drops[DropReason::BadField] == 1);
    CHECK(n.self_echo == 2);
    CHECK(n.accepted == 0);
    CHECK(e.roster().empty());
    // None of them was a member: the peer is alone, although a "host" of score 999 spoke.
    e.step(1500 * kMs);
    CHECK(e.decision().kind == DecisionKind::Host);
    CHECK(e.decision().alone);
}

TEST_CASE("net Election: the highest score wins, equal scores are broken by id") {
    SUBCASE("another peer is stronger: wait for its claim, then join it") {
        Election e(config(kSelf, 50), 0);
        hear(e, beaconOf(3, 90, BeaconRole::Discovering), 100 * kMs);
        hear(e, beaconOf(9, 20, BeaconRole::Discovering), 100 * kMs);
        e.step(1500 * kMs);
        CHECK(e.decision().kind == DecisionKind::Elect);
        CHECK(e.decision().host_id == 3);
        CHECK(e.beacon().role == BeaconRole::Electing);
        const BeaconResult r = hear(e, beaconOf(3, 90, BeaconRole::Host, 1), 1600 * kMs);
        CHECK(!r.decision_changed);  // inside the settle time
        CHECK(e.step(2000 * kMs));
        CHECK(e.decision().kind == DecisionKind::Join);
        CHECK(e.decision().host_id == 3);
        CHECK(e.decision().address == "10.0.0.3");
        CHECK(e.decision().port == 47003);
        CHECK(e.decision().term == 1);
        CHECK(e.decision().reason == DecisionReason::Elected);
        CHECK(e.beacon().role == BeaconRole::Peer);
        CHECK(e.beacon().following == 3);
    }
    SUBCASE("equal scores: the higher id is the winner") {
        Election low(config(kSelf, 100), 0);
        hear(low, beaconOf(kSelf + 1, 100, BeaconRole::Discovering), 100 * kMs);
        hear(low, beaconOf(kSelf - 1, 100, BeaconRole::Discovering), 100 * kMs);
        low.step(1500 * kMs);
        CHECK(low.decision().kind == DecisionKind::Elect);
        CHECK(low.decision().host_id == kSelf + 1);

        Election high(config(kSelf, 100), 0);
        hear(high, beaconOf(kSelf - 1, 100, BeaconRole::Discovering), 100 * kMs);
        high.step(1500 * kMs);
        CHECK(high.decision().kind == DecisionKind::Host);
        CHECK(!high.decision().alone);
        CHECK(high.decision().reason == DecisionReason::Elected);
    }
    SUBCASE("competing claims: the highest (term, score, id) after the settle time") {
        Election e(config(kSelf, 10), 0);
        hear(e, beaconOf(3, 90, BeaconRole::Discovering), 100 * kMs);
        e.step(1500 * kMs);
        hear(e, beaconOf(7, 95, BeaconRole::Host, 1), 1600 * kMs);
        hear(e, beaconOf(3, 90, BeaconRole::Host, 2), 1700 * kMs);
        hear(e, beaconOf(8, 99, BeaconRole::Host, 1), 1800 * kMs);
        e.step(2000 * kMs);
        CHECK(e.decision().host_id == 3);
    }
}

TEST_CASE("net Election: a winner that never claims is dropped and the vote is rerun") {
    SUBCASE("silent winner: timeout 1.5 s after the window") {
        Election e(config(kSelf, 50), 0);
        bool hosted_early = false;
        run(e, 0, 3500 * kMs, [&](uint64_t t) {
            if (due(t, 100 * kMs)) {
                hear(e,
                     beaconOf(900, 90,
                              t < 1500 * kMs ? BeaconRole::Discovering : BeaconRole::Electing),
                     t);
                hear(e, beaconOf(300, 40, BeaconRole::Electing), t);
            }
            if (t < 3000 * kMs) hosted_early |= e.decision().kind == DecisionKind::Host;
        });
        CHECK(!hosted_early);
        CHECK(e.decision().kind == DecisionKind::Host);
        CHECK(e.decision().reason == DecisionReason::ClaimTimeout);
    }
    SUBCASE("a winner still discovering gets its own window, then claims in time") {
        Election e(config(kSelf, 50), 0);
        run(e, 0, 3500 * kMs, [&](uint64_t t) {
            const BeaconRole role = t < 2600 * kMs ? BeaconRole::Discovering : BeaconRole::Host;
            if (due(t, 1000 * kMs) || t == 3200 * kMs)
                if (t <= 2500 * kMs || t == 3200 * kMs) hear(e, beaconOf(900, 90, role, 1), t);
        });
        CHECK(e.decision().kind == DecisionKind::Join);
        CHECK(e.decision().host_id == 900);
    }
    SUBCASE("a winner that says it is discovering forever is dropped one window later") {
        Election e(config(kSelf, 50), 0);
        uint64_t hosted_at = 0;
        run(e, 0, 6000 * kMs, [&](uint64_t t) {
            if (due(t)) hear(e, beaconOf(900, 90, BeaconRole::Discovering), t);
            if (!hosted_at && e.decision().kind == DecisionKind::Host) hosted_at = t;
        });
        // Our window end 1.5 + its window 1.5 + one interval 0.5 + the timeout 1.5.
        CHECK(hosted_at == 5000 * kMs);
    }
}

TEST_CASE("net Election: a winner dropped for claiming late is still followed when it claims") {
    Election e(config(kSelf, 50), 0);
    run(e, 0, 4000 * kMs, [&](uint64_t t) {
        if (due(t, 100 * kMs)) {
            hear(e, beaconOf(300, 90, BeaconRole::Electing), t);
            hear(e, beaconOf(200, 70, BeaconRole::Electing), t);
        }
    });
    // 300 timed out at 3.0 s; now 200 is the one we wait for.
    REQUIRE(e.decision().kind == DecisionKind::Elect);
    CHECK(e.decision().host_id == 200);
    CHECK(e.decision().reason == DecisionReason::ClaimTimeout);
    hear(e, beaconOf(300, 90, BeaconRole::Host, 1), 4100 * kMs);
    CHECK(e.decision().kind == DecisionKind::Join);
    CHECK(e.decision().host_id == 300);
}

TEST_CASE("net Election: a late joiner follows the running host, however strong it is") {
    Election e(config(kSelf, 999), 0);
    run(e, 0, 1600 * kMs, [&](uint64_t t) {
        if (due(t, 200 * kMs)) {
            hear(e, beaconOf(20, 10, BeaconRole::Host, 2), t);
            hear(e, beaconOf(30, 5, BeaconRole::Peer, 2, 20), t);
        }
    });
    CHECK(e.decision().kind == DecisionKind::Join);
    CHECK(e.decision().host_id == 20);
    CHECK(e.decision().reason == DecisionReason::RunningHost);
    CHECK(e.decision().term == 2);
}

TEST_CASE("net Election: stale claims and reordered beacons are ignored") {
    Election e(config(kSelf, 50), 0);
    hear(e, beaconOf(20, 10, BeaconRole::Host, 5), 100 * kMs);
    e.step(1500 * kMs);
    REQUIRE(e.decision().kind == DecisionKind::Join);
    const uint64_t generation = e.decision().generation;
    // Stronger, but a term below the one we follow: a host from before, not a claim now.
    BeaconResult r = hear(e, beaconOf(30, 99, BeaconRole::Host, 3), 1600 * kMs);
    CHECK(r.verdict == BeaconVerdict::StaleClaim);
    // An old datagram of our own host, overtaken by a newer one.
    r = hear(e, beaconOf(20, 10, BeaconRole::Host, 4), 1700 * kMs);
    CHECK(r.verdict == BeaconVerdict::Stale);
    e.step(2000 * kMs);
    CHECK(e.decision().host_id == 20);
    CHECK(e.decision().generation == generation);
    CHECK(e.counters().stale_claims == 1);
    CHECK(e.counters().stale == 1);
}

TEST_CASE("net Election: a flood of beacons and fake ids stays bounded and counted") {
    Election e(config(kSelf, 50), 0);
    std::mt19937_64 rng(7);
    size_t logs = 0;
    // 10 000 beacons in one second from one address, every one with a new id.
    for (int i = 0; i < 10000; ++i) {
        const uint64_t t = uint64_t(i) * 100;
        const Beacon b = beaconOf(1 + rng() % 1000000, 1, BeaconRole::Electing);
        const BeaconResult r = e.onBeacon(encodeBeacon(b), from(1), t);
        logs += r.log;
    }
    CHECK(e.roster().size() <= kMaxIdsPerAddress);
    CHECK(e.counters().flood >= 10000 - kMaxBeaconsPerAddressPerS);
    CHECK(logs <= 1);
    // One id, flooding from its own address: 16 a second get through.
    uint64_t accepted = e.counters().accepted;
    for (int i = 0; i < 100; ++i) {
        Beacon b = beaconOf(77, 1, BeaconRole::Electing);
        e.onBeacon(encodeBeacon(b), from(2000), 1000 * kMs + uint64_t(i) * 100);
    }
    CHECK(e.counters().accepted - accepted == kMaxBeaconsPerIdPerS);
    // Forged addresses, one id each: the roster and the rate table stop growing.
    for (uint32_t i = 0; i < 5000; ++i)
        e.onBeacon(encodeBeacon(beaconOf(5000 + i, 1, BeaconRole::Electing)), from(3000 + i),
                   1100 * kMs + i);
    CHECK(e.roster().size() <= kMaxRosterPeers);
    CHECK(e.counters().flood + e.counters().roster_full > 4000);
    // Once the flood stops, the fakes expire and a real peer gets in.
    run(e, 1200 * kMs, 4500 * kMs, [&](uint64_t t) {
        if (due(t, 10 * kMs)) hear(e, beaconOf(42, 60, BeaconRole::Electing), t);
    });
    bool found = false;
    for (const RosterPeer& p : e.roster()) found |= p.beacon.machine_id == 42;
    CHECK(found);
    CHECK(e.roster().size() == 1);
}

TEST_CASE("net Election: a host that cannot be reached is dropped for another") {
    SUBCASE("another claim is there: join it") {
        Election e(config(kSelf, 50), 0);
        hear(e, beaconOf(20, 90, BeaconRole::Host, 4), 100 * kMs);
        hear(e, beaconOf(21, 80, BeaconRole::Host, 4), 100 * kMs);
        e.step(1500 * kMs);
        REQUIRE(e.decision().host_id == 20);
        CHECK(e.onHostUnreachable(20, 1600 * kMs));
        CHECK(e.decision().kind == DecisionKind::Join);
        CHECK(e.decision().host_id == 21);
        CHECK(e.decision().reason == DecisionReason::HostUnreachable);
    }
    SUBCASE("no other claim: the strongest live member claims a newer term") {
        Election e(config(kSelf, 50), 0);
        hear(e, beaconOf(20, 90, BeaconRole::Host, 4), 100 * kMs);
        hear(e, beaconOf(30, 40, BeaconRole::Peer, 4, 20), 100 * kMs);
        e.step(1500 * kMs);
        CHECK(e.onHostUnreachable(20, 1600 * kMs));
        CHECK(e.decision().kind == DecisionKind::Host);
        CHECK(e.decision().term == 5);
        // It goes on claiming, even outbidding us, but for 10 s it is not followed again.
        run(e, 1700 * kMs, 9000 * kMs, [&](uint64_t t) {
            if (due(t)) hear(e, beaconOf(20, 90, BeaconRole::Host, 6), t);
        });
        CHECK(e.decision().kind == DecisionKind::Host);
        CHECK(e.decision().term == 5);
    }
}

TEST_CASE("net Election: host lost by beacon expiry or by ENet, next in line is expected") {
    for (bool enet : {false, true}) {
        CAPTURE(enet);
        Election e(config(kSelf, 25), 0);
        uint64_t changed_at = 0;
        for (uint64_t t = 0; t <= 6000 * kMs; t += 10 * kMs) {
            if (due(t, 100 * kMs)) {
                if (t < 2000 * kMs) hear(e, beaconOf(20, 90, BeaconRole::Host, 1), t);
                // The next in line claims term 2 at 4.1 s.
                hear(e,
                     t < 4000 * kMs ? beaconOf(30, 30, BeaconRole::Peer, 1, 20)
                                    : beaconOf(30, 30, BeaconRole::Host, 2),
                     t);
                hear(e, beaconOf(40, 20, BeaconRole::Peer, 1, 20), t);
            }
            if (enet && t == 3000 * kMs) e.onHostLost(t);
            e.step(t);
            if (!changed_at && e.decision().kind == DecisionKind::Elect) {
                changed_at = t;
                CHECK(e.decision().host_id == 30);
                CHECK(e.decision().reason == DecisionReason::HostLost);
            }
        }
        // Last host beacon at 1.6 s: expiry 2.25 s later, or the ENet timeout at 3.0 s.
        CHECK(changed_at == (enet ? 3000 : 3850) * kMs);
        CHECK(e.decision().kind == DecisionKind::Join);
        CHECK(e.decision().host_id == 30);
        CHECK(e.decision().term == 2);
        CHECK(e.decision().reason == DecisionReason::HostLost);
    }
}

TEST_CASE("net Election: with the ENet link up, lost host beacons are not a lost host") {
    Election e(config(kSelf, 25), 0);
    hear(e, beaconOf(20, 90, BeaconRole::Host, 1), 100 * kMs);
    e.step(1500 * kMs);
    REQUIRE(e.decision().kind == DecisionKind::Join);
    e.setHostLink(true);
    const uint64_t generation = e.decision().generation;
    run(e, 1500 * kMs, 8000 * kMs, [](uint64_t) {});  // no beacon at all for 6.5 s
    CHECK(e.decision().generation == generation);
    CHECK(e.onHostLost(8000 * kMs));  // ENet's timeout decides
    CHECK(e.decision().kind == DecisionKind::Host);
    CHECK(e.decision().reason == DecisionReason::HostLost);
}

TEST_CASE("net Election: a lost host heard again is followed again, an unreachable one not") {
    for (bool unreachable : {false, true}) {
        CAPTURE(unreachable);
        Election e(config(kSelf, 25), 0);
        hear(e, beaconOf(20, 90, BeaconRole::Host, 1), 100 * kMs);
        hear(e, beaconOf(30, 60, BeaconRole::Peer, 1, 20), 100 * kMs);
        e.step(1500 * kMs);
        if (unreachable)
            e.onHostUnreachable(20, 1600 * kMs);
        else
            e.onHostLost(1600 * kMs);
        // 30 is next in line for a lost host; a follower of a host only we cannot reach
        // will not claim, so with an unreachable host we claim ourselves at once.
        CHECK(e.decision().kind == (unreachable ? DecisionKind::Host : DecisionKind::Elect));
        // The host was only stalled: its beacons come back.
        run(e, 1700 * kMs, 2500 * kMs, [&](uint64_t t) {
            if (due(t, 100 * kMs)) {
                hear(e, beaconOf(20, 90, BeaconRole::Host, unreachable ? 3 : 1), t);
                hear(e, beaconOf(30, 60, BeaconRole::Peer, 1, 20), t);
            }
        });
        CHECK(e.decision().kind == (unreachable ? DecisionKind::Host : DecisionKind::Join));
        if (!unreachable) CHECK(e.decision().host_id == 20);
    }
}

TEST_CASE("net Election: split heal on the host side, both term orders") {
    SUBCASE("the other host is stronger: step down once it outbids our term") {
        Election e(config(kSelf, 50), 0);
        e.step(1500 * kMs);
        REQUIRE(e.decision().kind == DecisionKind::Host);
        BeaconResult r = hear(e, beaconOf(900, 80, BeaconRole::Host, 1), 2000 * kMs);
        CHECK(!r.decision_changed);  // same term: it is about to outbid us
        r = hear(e, beaconOf(900, 80, BeaconRole::Host, 2), 2100 * kMs);
        CHECK(r.decision_changed);
        CHECK(e.decision().kind == DecisionKind::Join);
        CHECK(e.decision().host_id == 900);
        CHECK(e.decision().reason == DecisionReason::SplitHeal);
    }
    SUBCASE("the other host is weaker with a newer term: outbid it and stay") {
        Election e(config(kSelf, 50), 0);
        e.step(1500 * kMs);
        REQUIRE(e.beaconDue(1500 * kMs));
        const uint64_t generation = e.decision().generation;
        const BeaconResult r = hear(e, beaconOf(100, 20, BeaconRole::Host, 3), 1700 * kMs);
        CHECK(!r.decision_changed);
        CHECK(e.decision().kind == DecisionKind::Host);
        CHECK(e.decision().term == 4);
        CHECK(e.decision().generation == generation);
        CHECK(e.nextBeaconUs() == 1700 * kMs);  // tell everyone now
        CHECK(e.beaconDue(1700 * kMs)->term == 4);
    }
}

TEST_CASE("net Election: nobody able to host, then a candidate appears") {
    Election e(config(kSelf, 0), 0);
    hear(e, beaconOf(20, 0, BeaconRole::Discovering), 100 * kMs);
    e.step(1500 * kMs);
    CHECK(e.decision().kind == DecisionKind::NoHost);
    hear(e, beaconOf(30, 70, BeaconRole::Electing), 1800 * kMs);
    CHECK(e.decision().kind == DecisionKind::Elect);
    CHECK(e.decision().host_id == 30);
    hear(e, beaconOf(30, 70, BeaconRole::Host, 1), 2400 * kMs);
    CHECK(e.decision().kind == DecisionKind::Join);
}

TEST_CASE("net Election: the decision does not change while nothing happens") {
    Election e(config(kSelf, 50), 0);
    uint64_t generation = 0;
    run(e, 0, 20000 * kMs, [&](uint64_t t) {
        if (due(t, 30 * kMs)) {
            // The host outbids somebody at 5 s: only the term moves.
            hear(e, beaconOf(20, 90, BeaconRole::Host, t < 5000 * kMs ? 1 : 3), t);
            hear(e, beaconOf(30, 10, BeaconRole::Peer, 3, 20), t);
        }
        if (t == 2000 * kMs) generation = e.decision().generation;
    });
    CHECK(e.decision().kind == DecisionKind::Join);
    CHECK(e.decision().term == 3);
    CHECK(e.decision().generation == generation);
    CHECK(generation == 1);
}

TEST_CASE("net Election: config check names the field") {
    CHECK(checkElectionConfig(config()).empty());
    ElectionConfig c = config();
    c.machine_id = 0;
    CHECK(checkElectionConfig(c).find("machine_id") == 0);
    c = config();
    c.session = "bad\xC3";
    CHECK(checkElectionConfig(c) == "session: invalid UTF-8 at byte 3 (truncated sequence)");
    c = config();
    c.session = std::string(33, 'x');
    CHECK(checkElectionConfig(c).find("session") == 0);
    c = config();
    c.host_port = 0;
    CHECK(checkElectionConfig(c).find("host_port") == 0);
}
