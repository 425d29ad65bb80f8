// Integration across network namespaces (issue 9 "Tests"): `lantern play` processes, one
// per NetLab node, find each other by real broadcast on the lab's own `lab0` interfaces
// (10.213.X.255; no beacon leaves the lab) on the default ports, with 5 % loss on every
// link by nftables. Shuffled scores and staggered starts still elect the highest; a fourth
// started later joins that host; the host killed → the next best hosts with every score
// kept; a node cut off by 100 % loss hosts on its own, and when the cut heals the session
// ends with one host and the loser's players keep their scores. Generous deadlines (the
// host renders on lavapipe on 2 shared cores); speed is `lantern bench --election`'s.
// Where namespaces are not permitted these skip loudly (LANTERN-SKIP); the "play election"
// cases are the loopback variant.
#include <thread>

#include "FaultSession.h"
#include "PlayTestUtil.h"
#include "telemetry/TelemetrySink.h"

using namespace lantern;
using namespace lantern::test;
using session::PlayCluster;

namespace {

std::unique_ptr<NetLab> makeLab(uint32_t nodes) {
    auto lab = NetLab::create(nodes);
    REQUIRE_MESSAGE(lab, (lab ? "" : lab.error()));
    return std::move(*lab);
}

// `ip netns exec <node's namespace>`, with ip's full path (sbin may not be on PATH).
std::vector<std::string> nodePrefix(const NetLab& lab, uint32_t node) {
    std::vector<std::string> prefix = lab.inside(node, {});
    prefix.front() = ipProgram();
    return prefix;
}

// Default ports: each namespace has its own, so nothing else on the machine can hold them.
PlayCluster labCluster(const std::string& name) {
    return playCluster(name, 120, {"--discovery", kNetLabIface});
}

std::vector<std::string> scored(uint32_t score, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"--score-override", std::to_string(score)};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}

// Staggered starts meet inside one window only if the last one's first beacons reach the
// first one before its window ends: with 1.5 s, 0.8 s of stagger, a slower process start
// on a loaded machine and 5 % loss on both ends of every link, that failed in CI (B heard
// C only, hosted, and A joined it, as the rules say). 4 s holds eight beacons of A.
const std::vector<std::string> kLongWindow = {"--discovery-window-ms", "4000"};

// machine → score of that machine's player in a roster record.
std::map<std::string, int64_t> scoreByMachine(const nlohmann::json& roster) {
    std::map<std::string, int64_t> out;
    const auto scores = scoresOf(roster);
    for (const auto& [player, machine] : machinesOf(roster)) out[machine] = scores.at(player);
    return out;
}

}  // namespace

TEST_CASE(
    "play netns: shuffled scores and staggered starts under 5 % loss elect the highest and a "
    "late fourth joins it and the next best hosts with every score kept when it is killed") {
    if (!netnsSkipOrFail("play netns: election and migration")) return;
    auto lab = makeLab(4);
    for (uint32_t node = 0; node < 4; ++node) {
        const auto loss = lab->setLoss(node, 5);
        REQUIRE_MESSAGE(loss, (loss ? "" : loss.error()));
    }
    PlayCluster c = labCluster("netns-elect");
    // Started in the order B, C, A, 0.4 s apart (inside one discovery window): A, the
    // highest, is neither first nor last.
    REQUIRE(c.start("B", scored(200, kLongWindow), nodePrefix(*lab, 1)).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    REQUIRE(c.start("C", scored(100, kLongWindow), nodePrefix(*lab, 2)).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    REQUIRE(c.start("A", scored(300, kLongWindow), nodePrefix(*lab, 0)).ok());
    settle(c, "A", {"B", "C"});
    CHECK(c.find("A")->child->log().find(", for 4.0 s;") != std::string::npos);
    for (const char* name : {"B", "C"})
        for (const auto& r : kindOf(c.records(name), "role")) CHECK(r.value("to", "") != "host");
    // The peers reached A over the lab, not loopback.
    CHECK(lastRole(c.records("B")).value("address", "").find(lab->address(0)) == 0);
    // A fourth started later joins the running host; it does not claim.
    REQUIRE(c.start("D", scored(50), nodePrefix(*lab, 3)).ok());
    REQUIRE_MESSAGE(PlayCluster::waitUntil([&] { return following(c, "D", "A"); }, 40), c.logs());
    CHECK(lastRole(c.records("D")).value("reason", "") == "running_host");
    REQUIRE_MESSAGE(PlayCluster::waitUntil([&] { return showing(c, "D", 0, 3); }, 60), c.logs());
    // B (next best) has the seat tokens and a warm host before A goes.
    REQUIRE_MESSAGE(PlayCluster::waitUntil(
                        [&] { return !kindOf(c.records("B"), "warm_host_ready").empty(); }, 60),
                    c.logs());
    std::this_thread::sleep_for(std::chrono::seconds(2));
    const uint64_t kill_us = telemetry::steadyMicros();
    c.find("A")->child->signal(SIGKILL);
    const bool resumed = PlayCluster::waitUntil(
        [&] {
            return c.role("B") == "host" && following(c, "C", "B") && following(c, "D", "B") &&
                   showing(c, "C", kill_us, 3) && showing(c, "D", kill_us, 3);
        },
        60);
    REQUIRE_MESSAGE(resumed, c.logs());
    checkScoresKept(c.records("B"), kill_us, 4);
    // The loss rules really dropped packets (beacons among them: they are most of a quiet
    // link's packets before the game starts).
    for (uint32_t node = 0; node < 4; ++node) {
        CAPTURE(node);
        CHECK(lab->lossDropped(node) > 0);
    }
    allExitCleanly(c);
}

TEST_CASE(
    "play netns: a node cut off hosts alone and when the cut heals one host is left and the "
    "loser's players keep their scores") {
    if (!netnsSkipOrFail("play netns: split heal")) return;
    auto lab = makeLab(3);
    const auto cut = lab->setLoss(0, 100);  // A hears nobody and nobody hears A
    REQUIRE_MESSAGE(cut, (cut ? "" : cut.error()));
    PlayCluster c = labCluster("netns-split");
    REQUIRE(c.start("A", scored(300), nodePrefix(*lab, 0)).ok());
    REQUIRE(c.start("B", scored(200), nodePrefix(*lab, 1)).ok());
    REQUIRE(c.start("C", scored(100), nodePrefix(*lab, 2)).ok());
    const bool split = PlayCluster::waitUntil(
        [&] {
            return c.role("A") == "host" && c.role("B") == "host" && following(c, "C", "B") &&
                   showing(c, "C", 0, 5) && showing(c, "A", 0, 5);
        },
        90);
    REQUIRE_MESSAGE(split, c.logs());
    std::this_thread::sleep_for(std::chrono::seconds(2));  // bots collect some fireflies
    const auto healed_link = lab->clearLoss(0);
    REQUIRE_MESSAGE(healed_link, (healed_link ? "" : healed_link.error()));
    const bool healed = PlayCluster::waitUntil(
        [&] { return following(c, "B", "A") && following(c, "C", "A") && c.hosts().size() == 1; },
        60);
    REQUIRE_MESSAGE(healed, c.logs());
    const auto b_rosters = kindOf(c.records("B"), "roster", "host");
    REQUIRE(!b_rosters.empty());
    const auto loser = scoreByMachine(b_rosters.back());
    CHECK(loser.count(c.machine("B")) == 1);
    CHECK(loser.count(c.machine("C")) == 1);
    // A applied B's handover: its roster lists B's and C's players with at least those
    // scores (they play on, so scores can only have grown).
    const bool moved = PlayCluster::waitUntil(
        [&] {
            const auto a = c.records("A");
            if (kindOf(a, "handover").empty()) return false;
            const auto rosters = kindOf(a, "roster", "host");
            if (rosters.empty()) return false;
            const auto now = scoreByMachine(rosters.back());
            for (const auto& [machine, score] : loser)
                if (!now.count(machine) || now.at(machine) < score) return false;
            return true;
        },
        30);
    CHECK_MESSAGE(moved, c.logs());
    allExitCleanly(c);
}
