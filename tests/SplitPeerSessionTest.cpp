// Integration, headless on loopback (issue 9: "a thin peer may also bring local players"):
// real `lantern play` processes (`--discovery lo`, a discovery port of the test's own) where
// the thin peer brings 2 local players: the host's roster has 3 players, the peer gets two
// views (different cameras: different pixels, side by side in its window) each driven by
// its own player's input; a host migration keeps that peer's two players and scores; and a
// connection that names a local player it does not have is dropped and counted (a real
// `lantern host` and a hand-made connection).
#include <set>
#include <thread>

#include "PlayTestUtil.h"
#include "net/NetThread.h"
#include "net/Wire.h"
#include "telemetry/TelemetrySink.h"

using namespace lantern;
using namespace lantern::test;
using namespace std::chrono_literals;
using session::PlayCluster;

namespace {

// view id → the newest input sequence its frames said they include (peer_frame input_seq).
std::map<int, uint64_t> newestInputByView(const std::vector<nlohmann::json>& records) {
    std::map<int, uint64_t> out;
    for (const auto& r : kindOf(records, "peer_frame")) {
        if (r.value("shown", 0) != 1) continue;
        uint64_t& n = out[r.value("view", -1)];
        n = std::max(n, r.value("input_seq", uint64_t(0)));
    }
    return out;
}

// The mean absolute difference of the left and right halves of a side-by-side picture.
double halvesDiffer(const fs::path& png) {
    auto img = readPng(png);
    REQUIRE_MESSAGE(img, png.string());
    const uint32_t half = img->width / 2;
    double sum = 0.0;
    for (uint32_t y = 0; y < img->height; ++y)
        for (uint32_t x = 0; x < half; ++x)
            for (int c = 0; c < 3; ++c)
                sum += std::abs(int(img->rgba[(size_t(y) * img->width + x) * 4 + c]) -
                                int(img->rgba[(size_t(y) * img->width + x + half) * 4 + c]));
    return sum / (double(half) * img->height * 3);
}

size_t playersOfMachine(const nlohmann::json& roster, const std::string& machine) {
    size_t n = 0;
    for (const auto& [player, m] : machinesOf(roster)) n += m == machine ? 1 : 0;
    return n;
}

}  // namespace

TEST_SUITE_BEGIN("multiprocess");

TEST_CASE("play session: a thin peer with 2 local players gets 2 players, 2 views, 2 inputs") {
    PlayCluster c = playCluster("split-peer");
    const fs::path shot = fs::path(LANTERN_BINARY_DIR) / "test-output" / "split-peer-B.png";
    fs::remove(shot);
    REQUIRE(c.start("A", member(300)).ok());
    REQUIRE(c.start("B", member(100, {"--local-players", "2", "--size", "640x180", "--screenshot",
                                      shot.string()}))
                .ok());
    settle(c, "A", {"B"});
    // The host lists 3 players: its own and B's two, each named and scored.
    const bool listed = PlayCluster::waitUntil(
        [&] {
            const auto rosters = kindOf(c.records("A"), "roster", "host");
            return !rosters.empty() && rosters.back().value("players", 0) == 3 &&
                   playersOfMachine(rosters.back(), c.machine("B")) == 2;
        },
        20);
    REQUIRE_MESSAGE(listed, c.logs());
    // Both of B's views arrive and each one's frames carry its own player's input.
    const bool both = PlayCluster::waitUntil(
        [&] {
            const auto seen = newestInputByView(c.records("B"));
            if (seen.size() != 2) return false;
            for (const auto& [view, seq] : seen)
                if (seq < 20) return false;
            return true;
        },
        60);
    CHECK_MESSAGE(both, c.logs());
    allExitCleanly(c);

    const auto b = c.records("B");
    const auto welcome = kindOf(b, "welcome");
    REQUIRE(!welcome.empty());
    CHECK(welcome.back().value("local_players", 0) == 2);
    const auto seen = newestInputByView(b);
    CHECK(seen.size() == 2);
    std::set<uint64_t> players;
    for (const auto& r : kindOf(b, "peer_frame")) players.insert(r.value("player", uint64_t(0)));
    CHECK(players.size() == 2);  // per-view records name their player
    // Input-to-photon per local player: both views measured it.
    std::set<int> measured;
    for (const auto& r : kindOf(b, "peer_frame"))
        if (r.value("input_to_photon_ms", -1.0) > 0.0) measured.insert(r.value("local", -1));
    CHECK(measured == std::set<int>{0, 1});
    // The host streamed both views to B's one connection.
    std::set<int> views;
    for (const auto& r : kindOf(c.records("A"), "host_stream_frame"))
        views.insert(r.value("view", -1));
    CHECK(views.size() == 2);
    // The composed picture: two cameras side by side, not one picture twice.
    REQUIRE(fs::exists(shot));
    CHECK(halvesDiffer(shot) > 4.0);
}

TEST_CASE(
    "play session: a split-screen peer keeps both players and their scores across a migration") {
    PlayCluster c = playCluster("split-migrate");
    REQUIRE(c.start("A", member(300)).ok());
    REQUIRE(c.start("B", member(200)).ok());
    REQUIRE(c.start("C", member(100, {"--local-players", "2", "--size", "640x180"})).ok());
    settle(c, "A", {"B", "C"});
    REQUIRE_MESSAGE(PlayCluster::waitUntil(
                        [&] { return !kindOf(c.records("B"), "warm_host_ready").empty(); }, 60),
                    c.logs());
    std::this_thread::sleep_for(std::chrono::seconds(2));  // bots collect some fireflies
    const auto first = kindOf(c.records("C"), "welcome");
    REQUIRE(!first.empty());
    REQUIRE(first.back().value("local_players", 0) == 2);
    const uint64_t quit_us = telemetry::steadyMicros();
    c.find("A")->child->signal(SIGINT);  // a handover on purpose
    CHECK_MESSAGE(c.find("A")->child->wait(40) == 0, c.logs());
    const bool resumed = PlayCluster::waitUntil(
        [&] {
            return c.role("B") == "host" && following(c, "C", "B") && showing(c, "C", quit_us, 3);
        },
        40);
    REQUIRE_MESSAGE(resumed, c.logs());
    // 4 players before and after (A's, B's, C's two), every score kept.
    checkScoresKept(c.records("B"), quit_us, 4);
    // C came back with both players (the one token covers them) and the same ids. (Its
    // frames after quit_us may still be the old host's last: wait for the new Welcome.)
    const bool rejoined =
        PlayCluster::waitUntil([&] { return kindOf(c.records("C"), "welcome").size() >= 2; }, 30);
    REQUIRE_MESSAGE(rejoined, c.logs());
    const auto welcomes = kindOf(c.records("C"), "welcome");
    CHECK(welcomes.back().value("rejoin", 0) == 1);
    CHECK(welcomes.back().value("local_players", 0) == 2);
    CHECK(welcomes.back().value("player", 0ull) == first.back().value("player", 0ull));
    const auto rosters = kindOf(c.records("B"), "roster", "host");
    REQUIRE(!rosters.empty());
    CHECK(playersOfMachine(rosters.back(), c.machine("C")) == 2);
    allExitCleanly(c);
}

TEST_CASE("host hardening: an Input for a local player the connection does not have is dropped") {
    const fs::path dir = sessionDir("split-forged-index");
    Process host(hostArgs(dir), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    // A real split-screen peer with 2 players (the players a forger would like to steer).
    Process pair(joinArgs(port, dir, "pair",
                          {"--bot", "--local-players", "2", "--seconds", "8", "--size", "320x96"}),
                 dir / "pair.log");
    REQUIRE_MESSAGE(pair.waitForLog("welcome:", 60), pair.log());
    // The forger: one player of its own, then Inputs for its "second" and "fourth" player.
    net::TransportConfig config;
    config.role = net::TransportRole::Client;
    config.port = port;
    net::NetThread forger(config, &telemetry::steadyMicros);
    std::string error;
    REQUIRE_MESSAGE(forger.start(error), error);
    net::PeerId hostPeer = 0;
    bool welcomed = false;
    const auto until = std::chrono::steady_clock::now() + 20s;
    while (!welcomed && std::chrono::steady_clock::now() < until) {
        net::NetEvent e;
        while (forger.poll(e)) {
            if (e.kind == net::NetEvent::Kind::Connect) {
                hostPeer = e.peer;
                net::Hello h;
                h.name = "forger";
                h.view_width = 64;
                h.view_height = 64;
                h.machine_id = 0xF0;
                forger.send(hostPeer, net::Channel::Control, net::encode(h));
            } else if (e.kind == net::NetEvent::Kind::Receive) {
                const net::Decoded d = net::decode(e.bytes, net::Direction::HostToPeer);
                if (d.ok && d.type == net::MessageType::Welcome) {
                    CHECK(std::get<net::Welcome>(d.message).more.empty());
                    welcomed = true;
                }
            }
        }
        std::this_thread::sleep_for(5ms);
    }
    REQUIRE_MESSAGE(welcomed, host.log());
    const int kForged = 60;
    for (int i = 1; i <= kForged; ++i) {
        net::Input in;
        in.local_index = i % 2 == 0 ? 1 : 3;
        in.sequence = uint32_t(i);
        in.count = 1;
        in.samples[0].look_x = 1.0f;
        in.samples[0].buttons = net::kButtonJump;
        forger.send(hostPeer, net::Channel::Input, net::encode(in));
        std::this_thread::sleep_for(10ms);
    }
    std::this_thread::sleep_for(500ms);
    forger.stop();
    CHECK_MESSAGE(pair.wait(60) == 0, pair.log());
    host.signal(SIGINT);
    REQUIRE_MESSAGE(host.wait(30) == 0, host.log());
    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    const auto lines = readJsonl(hosts[0]);
    uint64_t forged_conn = 0, pair_conn = 0;
    for (const auto& j : records(lines, "peer_joined")) {
        if (j.value("name", "") == "forger") forged_conn = j["conn"].get<uint64_t>();
        if (j.value("name", "") == "pair") {
            pair_conn = j["conn"].get<uint64_t>();
            CHECK(j.value("local_players", 0) == 2);
        }
    }
    REQUIRE(forged_conn != 0);
    REQUIRE(pair_conn != 0);
    uint64_t dropped = 0;
    for (const auto& d : records(lines, "drop")) {
        if (d.value("reason", "") != "bad_local_index") continue;
        CHECK(d.value("conn", 0ull) == forged_conn);  // never the honest pair's
        dropped += d.value("count", 0ull);
    }
    CHECK(dropped >= uint64_t(kForged) * 9 / 10);  // loopback: unreliable, but not lossy
    CHECK(dropped <= uint64_t(kForged));
}
