// Election, many peers: several Election objects on a shared fake clock exchange encoded
// beacons through ElectionSim (seeded loss and delay, late starts, crashes, partitions)
// and must end with exactly one host that every live peer follows.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <tuple>

#include "ElectionSim.h"

using namespace lantern::net;
using namespace lantern::net::test;

namespace {

constexpr uint64_t kMs = 1000;

uint64_t idOf(ElectionSim& sim, size_t i) {
    return sim.peer(i).config.machine_id;
}

// The host every live peer follows; fails the test if the session has not converged.
size_t requireSoleHost(ElectionSim& sim) {
    const std::optional<size_t> host = sim.soleHost();
    REQUIRE_MESSAGE(host.has_value(), "no single host at t=", sim.now() / kMs, " ms");
    return *host;
}

}  // namespace

TEST_CASE("net Election sim: 3 peers with shuffled scores agree on the highest") {
    std::array<uint32_t, 3> scores = {100, 200, 300};
    int runs = 0;
    do {
        CAPTURE(scores[0]);
        CAPTURE(scores[1]);
        ElectionSim sim(uint64_t(++runs));
        for (size_t i = 0; i < 3; ++i) sim.add(scores[i], 1000 + i);
        sim.runUntil(4000 * kMs);
        const size_t host = requireSoleHost(sim);
        CHECK(sim.peer(host).config.score == 300);
        CHECK(sim.at(host).decision().term == 1);
        CHECK(sim.at(host).decision().reason == DecisionReason::Elected);
        for (size_t i = 0; i < 3; ++i) {
            if (i == host) continue;
            const Decision& d = sim.at(i).decision();
            CHECK(d.address == ElectionSim::address(host).ipText());
            CHECK(d.port == sim.peer(host).config.host_port);
            CHECK(d.term == 1);
            CHECK(sim.peer(i).decision_changes == 2);  // Elect, then Join: no hops
        }
    } while (std::next_permutation(scores.begin(), scores.end()));
    CHECK(runs == 6);
}

TEST_CASE("net Election sim: equal scores, the highest id hosts") {
    ElectionSim sim(11);
    for (uint64_t id : {40, 90, 10, 70}) sim.add(500, id);
    sim.runUntil(4000 * kMs);
    CHECK(idOf(sim, requireSoleHost(sim)) == 90);
}

TEST_CASE("net Election sim: staggered windows converge on one host after the claim") {
    // Starts 0.6 s apart: at the first window end the rosters differ (the last peer has
    // just been heard by some), yet one claim settles it.
    for (size_t strongest = 0; strongest < 3; ++strongest) {
        CAPTURE(strongest);
        ElectionSim sim(100 + strongest);
        for (size_t i = 0; i < 3; ++i)
            sim.add(i == strongest ? 900 : uint32_t(100 + i), 10 + i, i * 600 * kMs);
        sim.runUntil(6000 * kMs);
        const size_t host = requireSoleHost(sim);
        CHECK(host == strongest);
        for (size_t i = 0; i < 3; ++i) CHECK(sim.peer(i).decision_changes <= 2);
    }
}

TEST_CASE("net Election sim: a late joiner follows the running host") {
    ElectionSim sim(5);
    sim.add(100, 1);
    sim.add(200, 2);
    sim.add(999, 3, 5000 * kMs);  // stronger, but the session is already playing
    sim.runUntil(9000 * kMs);
    CHECK(requireSoleHost(sim) == 1);
    CHECK(sim.at(2).decision().reason == DecisionReason::RunningHost);
    CHECK(sim.at(1).decision().generation == 1);  // the host never moved
}

TEST_CASE("net Election sim: host lost, the survivors agree on the next host") {
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        CAPTURE(seed);
        ElectionSim sim(seed, 0.05);
        std::mt19937_64 rng(seed);
        const std::array<uint32_t, 5> scores = {500, 400, 400, 300, 100};
        for (size_t i = 0; i < scores.size(); ++i) {
            const size_t p = sim.add(scores[i], 20 + rng() % 50 * 10 + i);
            // Some notice by an ENet timeout (1.5 s, jittered), the rest by beacon expiry.
            if (rng() % 2) sim.peer(p).enet_timeout_us = 1400 * kMs + rng() % (200 * kMs);
        }
        sim.runUntil(4000 * kMs);
        REQUIRE(requireSoleHost(sim) == 0);
        const uint32_t old_term = sim.at(0).decision().term;
        sim.kill(0);
        sim.runUntil(10000 * kMs);
        const size_t next = requireSoleHost(sim);
        // Deterministic: the highest (score, id) among the survivors, the two 400s by id.
        const size_t expected = idOf(sim, 1) > idOf(sim, 2) ? 1 : 2;
        CHECK(next == expected);
        CHECK(sim.at(next).decision().term > old_term);
        CHECK(sim.at(next).decision().reason == DecisionReason::HostLost);
    }
}

TEST_CASE("net Election sim: a split heals to one host, the lower one steps down") {
    // Two partitions elect a host each; group B also loses its first host, so its term is
    // ahead. Whichever has the higher (score, id) must end up hosting everyone.
    for (bool stronger_has_newer_term : {false, true}) {
        CAPTURE(stronger_has_newer_term);
        ElectionSim sim(77);
        const uint32_t a_score = stronger_has_newer_term ? 300 : 800;
        const size_t a_host = sim.add(a_score, 1, 0, 0);
        sim.add(100, 2, 0, 0);
        const size_t b_first = sim.add(900, 3, 0, 1);
        const size_t b_host = sim.add(500, 4, 0, 1);
        sim.add(50, 5, 0, 1);
        sim.runUntil(4000 * kMs);
        sim.kill(b_first);
        sim.runUntil(9000 * kMs);
        REQUIRE(sim.at(a_host).phase() == ElectionPhase::Hosting);
        REQUIRE(sim.at(b_host).phase() == ElectionPhase::Hosting);
        CHECK(sim.at(b_host).decision().term > sim.at(a_host).decision().term);
        sim.healed = true;
        sim.runUntil(14000 * kMs);
        const size_t winner = stronger_has_newer_term ? b_host : a_host;
        const size_t loser = stronger_has_newer_term ? a_host : b_host;
        CHECK(requireSoleHost(sim) == winner);
        CHECK(sim.at(loser).decision().kind == DecisionKind::Join);
        CHECK(sim.at(loser).decision().reason == DecisionReason::SplitHeal);
        // The winner only raised its term: it never stopped hosting.
        CHECK(sim.at(winner).decision().kind == DecisionKind::Host);
    }
}

TEST_CASE("net Election sim: a host stalled for 3 s takes its session back") {
    // Like a SIGSTOP: the peers' ENet links time out at 1.5 s and they migrate; when the
    // stronger host resumes, the split heals back to it.
    ElectionSim sim(21, 0.05);
    for (size_t i = 0; i < 4; ++i)
        sim.peer(sim.add(900 - uint32_t(i) * 100, 10 + i)).enet_timeout_us = 1500 * kMs;
    sim.runUntil(4000 * kMs);
    REQUIRE(requireSoleHost(sim) == 0);
    sim.stall(0, 3000 * kMs);
    sim.runUntil(6500 * kMs);
    // Migrated while it was gone (it still thinks it hosts: it has not run since).
    CHECK(sim.at(1).decision().kind == DecisionKind::Host);
    CHECK(sim.at(1).decision().reason == DecisionReason::HostLost);
    for (size_t i : {2, 3}) CHECK(sim.at(i).decision().host_id == idOf(sim, 1));
    sim.runUntil(9000 * kMs);
    CHECK(requireSoleHost(sim) == 0);
    CHECK(sim.at(0).decision().kind == DecisionKind::Host);
    CHECK(sim.at(0).decision().generation == 1);  // it never stopped hosting
}

TEST_CASE("net Election sim: 5 percent beacon loss, staggered starts, still one host") {
    size_t strongest_hosts = 0;
    const uint64_t seeds = 30;
    for (uint64_t seed = 1; seed <= seeds; ++seed) {
        CAPTURE(seed);
        ElectionSim sim(seed, 0.05);
        sim.max_delay_us = 40 * kMs;
        std::mt19937_64 rng(seed * 7919);
        size_t strongest = 0;
        for (size_t i = 0; i < 6; ++i) {
            sim.add(uint32_t(100 + rng() % 900), 1 + rng() % 100000, rng() % (1000 * kMs));
            if (std::tie(sim.peer(i).config.score, sim.peer(i).config.machine_id) >
                std::tie(sim.peer(strongest).config.score, sim.peer(strongest).config.machine_id))
                strongest = i;
        }
        sim.runUntil(6000 * kMs);
        const size_t host = requireSoleHost(sim);
        strongest_hosts += host == strongest;
        // And it stays that way.
        const uint64_t generation = sim.at(host).decision().generation;
        sim.runUntil(12000 * kMs);
        CHECK(requireSoleHost(sim) == host);
        CHECK(sim.at(host).decision().generation == generation);
    }
    // A host that claimed before the strongest finished its window keeps the session
    // (a running host is joined); that should be rare with windows 1.5 s long.
    CHECK(strongest_hosts >= seeds * 9 / 10);
}
