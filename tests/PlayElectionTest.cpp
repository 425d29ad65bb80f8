// Integration, headless on loopback (issue 9): real `lantern play` processes with
// overridden scores find each other by broadcast on `lo` (a discovery port of the test's
// own), elect the highest, a late joiner joins the running host, a killed host is
// replaced by the next best with every score kept, a host that quits hands over at once
// (with the scores), a host stalled for 3 s does not end
// its peers, and two hosts of one session after a split heal become one with the losing
// host's players moved over with their scores. Generous deadlines: lavapipe renders a few
// frames a second on these machines; speed is `lantern bench --election`'s business.
#include <thread>

#include "PlayTestUtil.h"
#include "telemetry/TelemetrySink.h"

using namespace lantern;
using namespace lantern::test;
using session::PlayCluster;

TEST_CASE("play election: three peers elect the highest score and a fourth joins the host") {
    PlayCluster c = playCluster("elect");
    REQUIRE(c.start("A", member(300)).ok());
    REQUIRE(c.start("B", member(200)).ok());
    REQUIRE(c.start("C", member(100)).ok());
    settle(c, "A", {"B", "C"});
    // Nobody but A ever hosted.
    for (const char* name : {"B", "C"})
        for (const auto& r : kindOf(c.records(name), "role")) CHECK(r.value("to", "") != "host");
    // A late joiner with a higher score joins the running host (rule 2), it does not claim.
    REQUIRE(c.start("D", member(400)).ok());
    REQUIRE_MESSAGE(PlayCluster::waitUntil([&] { return following(c, "D", "A"); }, 30), c.logs());
    CHECK(lastRole(c.records("D")).value("reason", "") == "running_host");
    REQUIRE_MESSAGE(PlayCluster::waitUntil([&] { return showing(c, "D", 0, 5); }, 60), c.logs());
    // The host's roster lists every machine's player, its own included.
    const bool listed = PlayCluster::waitUntil(
        [&] {
            const auto rosters = kindOf(c.records("A"), "roster", "host");
            if (rosters.empty()) return false;
            std::set<std::string> machines;
            for (const auto& [player, machine] : machinesOf(rosters.back()))
                machines.insert(machine);
            return machines.size() == 4 && machines.count(c.machine("D")) == 1;
        },
        10);
    CHECK_MESSAGE(listed, c.logs());
    allExitCleanly(c);
}

TEST_CASE("play election: a killed host is replaced by the next best and scores are kept") {
    PlayCluster c = playCluster("kill");
    REQUIRE(c.start("A", member(300)).ok());
    REQUIRE(c.start("B", member(200)).ok());
    REQUIRE(c.start("C", member(100)).ok());
    settle(c, "A", {"B", "C"});
    // B is next in line: it has the seat tokens and a warm host before A goes.
    const bool warm = PlayCluster::waitUntil(
        [&] { return !kindOf(c.records("B"), "warm_host_ready").empty(); }, 60);
    REQUIRE_MESSAGE(warm, c.logs());
    const auto standby = kindOf(c.records("B"), "standby");
    REQUIRE(!standby.empty());
    CHECK(standby.back().value("standby", 0) == 1);
    std::this_thread::sleep_for(std::chrono::seconds(2));  // bots collect some fireflies
    const uint64_t c_player = kindOf(c.records("C"), "welcome").front().value("player", 0ull);
    const uint64_t kill_us = telemetry::steadyMicros();
    c.find("A")->child->signal(SIGKILL);
    const bool resumed = PlayCluster::waitUntil(
        [&] {
            return c.role("B") == "host" && following(c, "C", "B") && showing(c, "C", kill_us, 3) &&
                   showing(c, "B", kill_us, 3);
        },
        40);
    REQUIRE_MESSAGE(resumed, c.logs());
    const auto b = c.records("B");
    // Every survivor wrote the migration's parts.
    for (const std::string name : {"B", "C"}) {
        CAPTURE(name);
        std::set<std::string> phases;
        for (const auto& m : kindOf(c.records(name), "migration"))
            if (m.value("t_us", uint64_t(0)) >= kill_us) phases.insert(m.value("phase", ""));
        CHECK(phases.count("detect") == 1);
        CHECK(phases.count("elect") == 1);
        CHECK(phases.count("first_frame") == 1);
    }
    const auto restore = kindOf(b, "migration");
    const auto restored = std::find_if(restore.begin(), restore.end(), [](const auto& m) {
        return m.value("phase", "") == "restore";
    });
    REQUIRE(restored != restore.end());
    CHECK(restored->value("with_token", 0) >= 1);  // C's seat came with its token
    checkScoresKept(b, kill_us, 3);
    // C got its own player back from the new host (with the old host's token).
    const auto welcomes = kindOf(c.records("C"), "welcome");
    REQUIRE(welcomes.size() >= 2);
    CHECK(welcomes.back().value("player", 0ull) == c_player);
    CHECK(welcomes.back().value("rejoin", 0) == 1);
    allExitCleanly(c);
}

TEST_CASE("play election: a host that quits on purpose hands over at once and scores are kept") {
    PlayCluster c = playCluster("quit");
    REQUIRE(c.start("A", member(300)).ok());
    REQUIRE(c.start("B", member(200)).ok());
    REQUIRE(c.start("C", member(100)).ok());
    settle(c, "A", {"B", "C"});
    REQUIRE_MESSAGE(PlayCluster::waitUntil(
                        [&] { return !kindOf(c.records("B"), "warm_host_ready").empty(); }, 60),
                    c.logs());
    std::this_thread::sleep_for(std::chrono::seconds(2));  // bots collect some fireflies
    const uint64_t quit_us = telemetry::steadyMicros();
    c.find("A")->child->signal(SIGINT);  // Ctrl-C: a normal end
    CHECK_MESSAGE(c.find("A")->child->wait(40) == 0, c.logs());
    const bool resumed = PlayCluster::waitUntil(
        [&] {
            return c.role("B") == "host" && following(c, "C", "B") && showing(c, "C", quit_us, 3);
        },
        40);
    REQUIRE_MESSAGE(resumed, c.logs());
    // The survivors learnt it from the host (Bye or its leaving beacon), not from a timeout.
    for (const std::string name : {"B", "C"}) {
        CAPTURE(name);
        const auto detects = kindOf(c.records(name), "migration");
        const auto detect = std::find_if(detects.begin(), detects.end(), [&](const auto& m) {
            return m.value("phase", "") == "detect" && m.value("t_us", uint64_t(0)) >= quit_us;
        });
        REQUIRE(detect != detects.end());
        CHECK(detect->value("how", "") != "enet_timeout");
    }
    checkScoresKept(c.records("B"), quit_us, 3);
    allExitCleanly(c);
}

TEST_CASE("play election: a host stopped for 3 s does not end its peers") {
    PlayCluster c = playCluster("stall");
    REQUIRE(c.start("A", member(300)).ok());
    REQUIRE(c.start("B", member(200)).ok());
    REQUIRE(c.start("C", member(100)).ok());
    settle(c, "A", {"B", "C"});
    c.find("A")->child->signal(SIGSTOP);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    c.find("A")->child->signal(SIGCONT);
    const uint64_t back_us = telemetry::steadyMicros();
    // Whatever the session did meanwhile (B may have taken over; A, the stronger, wins
    // it back by the split-heal rule), every peer plays on, under one host.
    const bool playing = PlayCluster::waitUntil(
        [&] {
            return c.hosts().size() == 1 && showing(c, "B", back_us + 3'000'000, 3) &&
                   showing(c, "C", back_us + 3'000'000, 3);
        },
        60);
    REQUIRE_MESSAGE(playing, c.logs());
    for (auto& p : c.processes()) CHECK_MESSAGE(p.child->wait(0) == -1, p.name << " ended");
    allExitCleanly(c);
}

TEST_CASE(
    "play election: a healed split leaves one host and the loser's players keep their scores") {
    PlayCluster c = playCluster("split");
    // A hears neither B nor C, and they do not hear A, for the first 25 s: two hosts.
    REQUIRE(c.start("A", member(300, {"--test-deaf-to", "B,C", "--test-deaf-ms", "25000"})).ok());
    REQUIRE(c.start("B", member(200, {"--test-deaf-to", "A", "--test-deaf-ms", "25000"})).ok());
    REQUIRE(c.start("C", member(100, {"--test-deaf-to", "A", "--test-deaf-ms", "25000"})).ok());
    const bool split = PlayCluster::waitUntil(
        [&] {
            return c.role("A") == "host" && c.role("B") == "host" && following(c, "C", "B") &&
                   showing(c, "C", 0, 5);
        },
        24);
    REQUIRE_MESSAGE(split, c.logs());
    // The split heals: B (lower) steps down, B and C move to A.
    const bool healed = PlayCluster::waitUntil(
        [&] { return following(c, "B", "A") && following(c, "C", "A") && c.hosts().size() == 1; },
        40);
    REQUIRE_MESSAGE(healed, c.logs());
    // B's last roster as host: the scores its players had in its game.
    std::map<std::string, int64_t> loser;
    const auto b_rosters = kindOf(c.records("B"), "roster", "host");
    REQUIRE(!b_rosters.empty());
    {
        const auto scores = scoresOf(b_rosters.back());
        for (const auto& [player, machine] : machinesOf(b_rosters.back()))
            loser[machine] = scores.at(player);
    }
    CHECK(loser.count(c.machine("B")) == 1);
    CHECK(loser.count(c.machine("C")) == 1);
    // A applied B's handover, and its roster shows B's and C's players with at least those
    // scores (they keep playing, so they can only have grown).
    const bool moved = PlayCluster::waitUntil(
        [&] {
            const auto a = c.records("A");
            if (kindOf(a, "handover").empty()) return false;
            const auto rosters = kindOf(a, "roster", "host");
            if (rosters.empty()) return false;
            const auto scores = scoresOf(rosters.back());
            std::map<std::string, int64_t> now;
            for (const auto& [player, machine] : machinesOf(rosters.back()))
                now[machine] = scores.at(player);
            for (const auto& [machine, score] : loser)
                if (!now.count(machine) || now[machine] < score) return false;
            return true;
        },
        20);
    CHECK_MESSAGE(moved, c.logs());
    allExitCleanly(c);
}
