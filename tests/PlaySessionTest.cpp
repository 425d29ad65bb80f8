// `lantern play` in a window (under a private Xvfb): a windowed thin peer whose host is
// killed becomes the host in the same process, the same window and with the same player
// (the host's own views are drawn into the thin peer's SDL window, so nothing is
// recreated), and what it shows at the end is its own view, not a black window.
#include <thread>

#include "PlayTestUtil.h"
#include "XvfbServer.h"
#include "telemetry/TelemetrySink.h"

using namespace lantern;
using namespace lantern::test;
using session::PlayCluster;

TEST_CASE("play session: a windowed thin peer that becomes host keeps its window and player") {
    XvfbServer x(300);
    REQUIRE_MESSAGE(x.ready(),
                    "Xvfb did not start (install Debian's xvfb: tools/lantern.sh setup)");
    session::PlayClusterDesc d;
    d.dir = sessionDir("play-windowed");
    d.program = lanternProgram();
    d.common = {"--session",
                "t-windowed-" + std::to_string(getpid()),
                "--discovery",
                "lo",
                "--discovery-port",
                std::to_string(session::pickFreeUdpPort()),
                "--bot",
                "--size",
                "320x180",
                "--fps",
                "30",
                "--seconds",
                "90"};
    PlayCluster c(d);
    REQUIRE(c.start("A", member(300, {"--headless"})).ok());
    const auto shot = d.dir / "B.png";
    REQUIRE(c.start("B", member(200, {"--screenshot", shot.string()}),
                    {"/usr/bin/env", "DISPLAY=" + x.display()})
                .ok());
    const bool playing = PlayCluster::waitUntil(
        [&] {
            const auto role = lastRole(c.records("B"));
            return !role.is_null() && role.value("to", "") == "peer" &&
                   framesAfter(c.records("B"), 0) >= 5;
        },
        60);
    REQUIRE_MESSAGE(playing, c.logs());
    const auto first = kindOf(c.records("B"), "role").front();
    CHECK(first.value("video", "") == "x11");  // a real window, not the dummy driver
    const uint64_t player = kindOf(c.records("B"), "welcome").front().value("player", 0ull);
    REQUIRE(PlayCluster::waitUntil(
        [&] { return !kindOf(c.records("B"), "warm_host_ready").empty(); }, 60));
    const uint64_t kill_us = telemetry::steadyMicros();
    c.find("A")->child->signal(SIGKILL);
    const bool hosting = PlayCluster::waitUntil(
        [&] { return c.role("B") == "host" && framesAfter(c.records("B"), kill_us) >= 5; }, 40);
    REQUIRE_MESSAGE(hosting, c.logs());
    // The same process, the same player: its own entry in its roster as host.
    const auto rosters = kindOf(c.records("B"), "roster", "host");
    REQUIRE(!rosters.empty());
    bool mine = false;
    for (const auto& [id, machine] : machinesOf(rosters.back()))
        mine = mine || (id == player && machine == c.machine("B"));
    CHECK_MESSAGE(mine, "player " << player << " is not B's own in B's roster");
    const auto codes = c.stopAll(40);
    CHECK_MESSAGE(codes[1] == 0, c.logs());
    // The window showed the game to the end (its last picture, as host, is not black).
    auto image = readPng(shot);
    REQUIRE_MESSAGE(image, c.logs());
    CHECK(image->width == 320);
    double sum = 0.0;
    for (size_t i = 0; i < image->rgba.size(); i += 4)
        sum += image->rgba[i] + image->rgba[i + 1] + image->rgba[i + 2];
    CHECK(sum / double(image->rgba.size() / 4) > 10.0);
}

// `lantern play --tier rt-shadows` (forced, so lavapipe traces): the first host and the
// standby that takes over after it is killed both create their device with the ray path,
// write a `tier` record at rt-shadows and draw their frames with rays (host_frame's
// rt_frames counts frames recorded at rt-shadows).
TEST_CASE("play session: a play host and its migrated successor trace at --tier rt-shadows") {
    session::PlayCluster c = playCluster("rt-tier", 90);
    REQUIRE(c.start("A", member(300, {"--tier", "rt-shadows"})).ok());
    REQUIRE(c.start("B", member(200, {"--tier", "rt-shadows"})).ok());
    settle(c, "A", {"B"});
    const auto tierOf = [&](const std::string& name) {
        const auto tiers = kindOf(c.records(name), "tier");
        return tiers.empty() ? nlohmann::json() : tiers.back();
    };
    // Frames drawn at rt-shadows between its first and last host_frame after `after_us`
    // (the counter also holds the warm-up's and the calibration's).
    const auto rtFrames = [&](const std::string& name, uint64_t after_us) {
        std::vector<uint64_t> counts;
        for (const auto& r : kindOf(c.records(name), "host_frame"))
            if (r.value("t_us", uint64_t(0)) >= after_us)
                counts.push_back(r.value("rt_frames", uint64_t(0)));
        return counts.size() < 2 ? uint64_t(0) : counts.back() - counts.front();
    };
    const nlohmann::json a = tierOf("A");
    REQUIRE_MESSAGE(!a.is_null(), c.logs());
    CHECK(a.value("tier", "") == "rt-shadows");
    CHECK(a.value("rt_path", "") != "none");
    CHECK(a.value("forced", 0) == 1);
    CHECK(a.value("source", "").rfind("warm ", 0) == 0);
    CHECK(rtFrames("A", 0) >= 4);
    REQUIRE(PlayCluster::waitUntil(
        [&] { return !kindOf(c.records("B"), "warm_host_ready").empty(); }, 60));
    const uint64_t kill_us = telemetry::steadyMicros();
    c.find("A")->child->signal(SIGKILL);
    // Its frames as host (framesAfter also counts the frames it still showed as a peer).
    const bool hosting = PlayCluster::waitUntil(
        [&] { return c.role("B") == "host" && rtFrames("B", kill_us) >= 2; }, 60);
    CHECK_MESSAGE(hosting, c.logs());
    const nlohmann::json b = tierOf("B");
    REQUIRE_MESSAGE(!b.is_null(), c.logs());
    CHECK(b.value("tier", "") == "rt-shadows");
    // The standby calibrated while it was built (cache or measured), not at take-over.
    CHECK(b.value("source", "").rfind("warm ", 0) == 0);
    CHECK(c.logs().find("calibrating ") == std::string::npos);  // no host measured at take-over
    const auto codes = c.stopAll(40);
    CHECK_MESSAGE(codes[1] == 0, c.logs());
}
