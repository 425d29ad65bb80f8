// Integration, headless on loopback (issue: thin peers): a real `lantern host` on lavapipe
// and real `lantern join` processes. Each peer shows its own view (matching the host's
// readback within JPEG tolerance, unlike the other peer's), clock offsets find an
// injected skew, a 90° turn first shows in the frame whose header says it includes it.
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <regex>
#include <sstream>

#include "SessionTestUtil.h"
#include "XvfbServer.h"

using namespace lantern;
using namespace lantern::test;

namespace {

int viewOf(const fs::path& peer_file) {
    const auto welcome = records(readJsonl(peer_file), "welcome");
    REQUIRE(welcome.size() == 1);
    return welcome[0]["view"].get<int>();
}

fs::path peerFileNamed(const fs::path& dir, const std::string& name) {
    for (const auto& f : telemetryFiles(dir, "peer")) {
        const auto roles = records(readJsonl(f), "role");
        if (!roles.empty() && roles[0].value("name", "") == name) return f;
    }
    FAIL("no peer telemetry file for " << name << " in " << dir);
    return {};
}

// Frame ids for which both the host's readback and the peer's whole frame were written.
std::vector<uint64_t> pairedFrames(const fs::path& dir, int view) {
    std::vector<uint64_t> ids;
    const std::regex name("peer-view" + std::to_string(view) + "-frame([0-9]+)\\.png");
    for (const auto& e : fs::directory_iterator(dir)) {
        std::smatch m;
        const std::string file = e.path().filename().string();
        if (!std::regex_match(file, m, name)) continue;
        const uint64_t id = std::stoull(m[1]);
        if (fs::exists(dir / ("host-view" + std::to_string(view) + "-frame" + m[1].str() + ".png")))
            ids.push_back(id);
    }
    std::sort(ids.begin(), ids.end());
    return ids;
}

fs::path hostShot(const fs::path& dir, int view, uint64_t id) {
    return dir / ("host-view" + std::to_string(view) + "-frame" + std::to_string(id) + ".png");
}
fs::path peerShot(const fs::path& dir, int view, uint64_t id) {
    return dir / ("peer-view" + std::to_string(view) + "-frame" + std::to_string(id) + ".png");
}

// Light-yellow overlay text pixels in the top-left corner of a screenshot.
size_t overlayPixels(const fs::path& png) {
    auto img = readPng(png);
    REQUIRE_MESSAGE(img, png.string());
    size_t n = 0;
    for (uint32_t y = 0; y < std::min(img->height, 90u); ++y) {
        for (uint32_t x = 0; x < std::min(img->width, 400u); ++x) {
            const uint8_t* p = &img->rgba[(size_t(y) * img->width + x) * 4];
            if (p[0] > 240 && p[1] > 240 && p[2] > 100 && p[2] < 160) ++n;
        }
    }
    return n;
}

}  // namespace

// Real processes with timing assertions: ctest runs these alone (tests/README.md).
TEST_SUITE_BEGIN("multiprocess");

TEST_CASE("stream session: two thin peers each see their own view, clocks line up") {
    const fs::path dir = sessionDir("two-peers");
    Process host(hostArgs(dir, {"--dump-frames", dir.string(), "--dump-every", "3"}),
                 dir / "host.log");
    REQUIRE(host.started());
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    const int64_t skew = 250'000'000;  // peer B's clock runs 250 s ahead of the host's
    Process a(
        joinArgs(port, dir, "A",
                 {"--bot", "--seed", "1", "--seconds", "7", "--size", "320x192", "--dump-frames",
                  dir.string(), "--overlay", "--screenshot", (dir / "A.png").string()}),
        dir / "A.log");
    Process b(joinArgs(port, dir, "B",
                       {"--bot", "--seed", "2", "--seconds", "7", "--size", "320x192",
                        "--dump-frames", dir.string(), "--test-clock-skew-us", std::to_string(skew),
                        "--screenshot", (dir / "B.png").string()}),
              dir / "B.log");
    CHECK_MESSAGE(a.wait(60) == 0, a.log());
    CHECK_MESSAGE(b.wait(60) == 0, b.log());
    host.signal(SIGINT);
    REQUIRE_MESSAGE(host.wait(30) == 0, host.log());

    const fs::path fa = peerFileNamed(dir, "A"), fb = peerFileNamed(dir, "B");
    const int va = viewOf(fa), vb = viewOf(fb);
    CHECK(va != vb);
    for (const auto& f : {fa, fb}) {
        const auto exit = records(readJsonl(f), "peer_exit");
        REQUIRE(exit.size() == 1);
        CHECK(exit[0]["frames_shown"].get<int>() >= 5);
        CHECK(exit[0]["corrupt"].get<int>() == 0);
        CHECK(!records(readJsonl(f), "peer_frame").empty());
    }
    // Each peer's picture is the host's readback of *its* view, within JPEG tolerance.
    for (const auto& [mine, other] : {std::pair{va, vb}, std::pair{vb, va}}) {
        const auto ids = pairedFrames(dir, mine);
        REQUIRE_MESSAGE(!ids.empty(),
                        "no frame both dumped by the host and shown whole, view " << mine);
        for (uint64_t id : ids) {
            CAPTURE(id);
            const double match = rmseOf(hostShot(dir, mine, id), peerShot(dir, mine, id));
            CHECK(match < 12.0);  // PSNR > 26.5 dB: JPEG at the controller's quality (40-90)
            if (fs::exists(hostShot(dir, other, id))) {
                const double cross = rmseOf(hostShot(dir, other, id), peerShot(dir, mine, id));
                CHECK(cross > 2.5 * match);
                CHECK(cross > 20.0);
            }
        }
    }
    // Clock sync: B's estimate of (host − B) is the injected −skew within RTT/2 (+ 1 ms of
    // scheduling on this shared machine); A sees no skew.
    const auto net_b = records(readJsonl(fb), "net");
    REQUIRE(!net_b.empty());
    const auto& last_b = net_b.back();
    CHECK(last_b["clock_samples"].get<int>() > 0);
    const double rtt_b_us = last_b["rtt_ms"].get<double>() * 1000.0;
    CHECK(std::abs(last_b["offset_us"].get<double>() + double(skew)) <= rtt_b_us / 2 + 1000.0);
    const auto net_a = records(readJsonl(fa), "net");
    REQUIRE(!net_a.empty());
    CHECK(std::abs(net_a.back()["offset_us"].get<double>()) <=
          net_a.back()["rtt_ms"].get<double>() * 500.0 + 1000.0);
    // Input-to-photon is measured on each peer's own clock, so B's skew does not show in it.
    for (const auto& f : {fa, fb}) {
        const auto exit = records(readJsonl(f), "peer_exit")[0];
        CHECK(exit["input_to_photon_p50_ms"].get<double>() > 0.0);
        CHECK(exit["input_to_photon_p50_ms"].get<double>() < 5000.0);
        CHECK(exit["age_p50_ms"].get<double>() > 0.0);
        CHECK(exit["age_p50_ms"].get<double>() < 5000.0);
    }
    // The F3 overlay (shown from the start on A) is in A's window, not in B's.
    CHECK(overlayPixels(dir / "A.png") > 200);
    CHECK(overlayPixels(dir / "B.png") < 20);
    // Host side: per-frame stream records joined to the peer's by frame id.
    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    const auto host_lines = readJsonl(hosts[0]);
    CHECK(records(host_lines, "host_stream_frame").size() >= 10);
    CHECK(records(host_lines, "peer_joined").size() == 2);
    CHECK(!records(host_lines, "peer_summary").empty());
    // The tier decided at start from the calibration run (measured, or this build's cache);
    // a slower build (the sanitizers') may decide again for the two views (TierInPlay).
    const auto tier = records(host_lines, "tier");
    REQUIRE(!tier.empty());
    CHECK(tier[0]["workload"] == "1 view of 640x360");
    for (size_t i = 1; i < tier.size(); ++i) {  // one view or both, at the peers' size
        const std::string work = tier[i]["workload"];
        CHECK(work.find(" of 320x192") != std::string::npos);
    }
    CHECK(tier[0]["tier"] == "raster");
    CHECK(tier[0]["raster_ms"].get<double>() > 0.0);
    CHECK(tier[0]["budget_ms"].get<double>() == doctest::Approx(1000.0 / 30.0));
    const std::string source = tier[0]["source"];
    CHECK((source == "measured" || source == "cache"));
}

TEST_CASE("stream session: a 90 degree turn first shows in the frame that says it includes it") {
    const fs::path dir = sessionDir("turn");
    Process host(hostArgs(dir), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    Process peer(joinArgs(port, dir, "T",
                          {"--seconds", "6", "--size", "320x192", "--dump-frames", dir.string(),
                           "--test-turn-at-ms", "3000"}),
                 dir / "T.log");
    // A second peer that sends only neutral input: T's turn must not move *its* view.
    const fs::path idle_dir = dir / "idle";
    fs::create_directories(idle_dir);
    Process idle(
        joinArgs(port, dir, "idle",
                 {"--seconds", "6", "--size", "320x192", "--dump-frames", idle_dir.string()}),
        dir / "idle.log");
    REQUIRE_MESSAGE(peer.wait(60) == 0, peer.log());
    REQUIRE_MESSAGE(idle.wait(60) == 0, idle.log());
    host.signal(SIGINT);
    host.wait(30);
    const auto lines = readJsonl(peerFileNamed(dir, "T"));
    const auto turn = records(lines, "input_turn");
    REQUIRE(turn.size() == 1);  // only T turned
    const uint64_t s = turn[0]["seq"].get<uint64_t>();
    const int view = records(lines, "welcome")[0]["view"].get<int>();
    // The frames the peer wrote whole, with the input sequence their header says they include.
    // Only frames shown from 1.5 s before the turn on: earlier ones may predate the idle
    // peer's avatar and lantern walking in, which changes the picture too.
    const uint64_t turn_us = turn[0]["t_us"].get<uint64_t>();
    std::map<uint64_t, uint64_t> seq_of;  // frame id → last input applied
    for (const auto& f : records(lines, "peer_frame")) {
        if (f["presented_us"].get<uint64_t>() + 1'500'000 < turn_us) continue;
        seq_of[f["frame"].get<uint64_t>()] = f["input_seq"].get<uint64_t>();
    }
    std::vector<uint64_t> before, after;
    for (const auto& e : fs::directory_iterator(dir)) {
        std::smatch m;
        const std::string file = e.path().filename().string();
        if (!std::regex_match(file, m, std::regex("peer-view[0-9]+-frame([0-9]+)\\.png"))) continue;
        const uint64_t id = std::stoull(m[1]);
        if (!seq_of.count(id)) continue;
        (seq_of[id] < s ? before : after).push_back(id);
    }
    std::sort(before.begin(), before.end());
    std::sort(after.begin(), after.end());
    REQUIRE_MESSAGE(before.size() >= 2, "whole frames before the turn: " << before.size());
    REQUIRE_MESSAGE(!after.empty(), "no whole frame after the turn");
    const fs::path last_before = peerShot(dir, view, before.back());
    const fs::path first_after = peerShot(dir, view, after.front());
    // Before s the view holds still (only fireflies move); the first frame that says it
    // includes s shows the quarter turn, and so does every later one.
    double still = 0.0;
    for (size_t i = 0; i + 1 < before.size(); ++i)
        still = std::max(still, rmseOf(peerShot(dir, view, before[i]), last_before));
    const double turned = rmseOf(last_before, first_after);
    CAPTURE(still);
    CAPTURE(turned);
    CHECK(turned > 20.0);
    CHECK(turned > 3.0 * still);
    for (uint64_t id : after) CHECK(rmseOf(last_before, peerShot(dir, view, id)) > 2.0 * still);
    // Authority: the idle peer's view held still through T's turn (fireflies and T's
    // avatar may move in it, its camera may not). Its whole frames shown within 1.5 s of
    // the turn (one monotonic clock for all processes on this machine) are compared.
    std::map<uint64_t, uint64_t> shown_at;
    for (const auto& f : records(readJsonl(peerFileNamed(dir, "idle")), "peer_frame"))
        shown_at[f["frame"].get<uint64_t>()] = f["presented_us"].get<uint64_t>();
    std::vector<fs::path> idle_frames;
    for (const auto& e : fs::directory_iterator(idle_dir)) {
        std::smatch m;
        const std::string file = e.path().filename().string();
        if (!std::regex_match(file, m, std::regex("peer-view[0-9]+-frame([0-9]+)\\.png"))) continue;
        const auto at = shown_at.find(std::stoull(m[1]));
        if (at == shown_at.end()) continue;
        const int64_t dt = int64_t(at->second) - int64_t(turn_us);
        if (dt > -1'500'000 && dt < 1'500'000) idle_frames.push_back(e.path());
    }
    REQUIRE(idle_frames.size() >= 2);
    double idle_change = 0.0;
    for (const auto& f : idle_frames)
        idle_change = std::max(idle_change, rmseOf(idle_frames.front(), f));
    CAPTURE(idle_change);
    CHECK(idle_change < 0.5 * turned);
}

TEST_CASE("stream session: a windowed host and a windowed thin peer under Xvfb") {
    XvfbServer x;
    REQUIRE_MESSAGE(x.ready(),
                    "Xvfb did not start (install Debian's xvfb: tools/lantern.sh setup)");
    const fs::path dir = sessionDir("windowed");
    const std::string display = "DISPLAY=" + x.display();
    // The host plays too (its bot in its own window) and streams the peer's view.
    Process host({display, lanternProgram(), "host", "--bind", "127.0.0.1", "--port", "0", "--bot",
                  "--size", "320x180", "--telemetry-dir", dir.string()},
                 dir / "host.log", "/usr/bin/env");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    CHECK(host.log().find("windowed") != std::string::npos);
    Process peer({display, lanternProgram(), "join", "127.0.0.1:" + std::to_string(port), "--bot",
                  "--name", "win", "--seconds", "5", "--size", "320x192", "--overlay",
                  "--screenshot", (dir / "win.png").string(), "--telemetry-dir", dir.string()},
                 dir / "win.log", "/usr/bin/env");
    REQUIRE_MESSAGE(peer.wait(60) == 0, peer.log());
    CHECK_MESSAGE(peer.log().find("(x11 video") != std::string::npos, peer.log());
    host.signal(SIGINT);
    CHECK_MESSAGE(host.wait(30) == 0, host.log());
    const auto exit = records(readJsonl(peerFileNamed(dir, "win")), "peer_exit");
    REQUIRE(exit.size() == 1);
    CHECK(exit[0]["frames_shown"].get<int>() > 5);
    // What the window showed: the streamed picture (not black) with the overlay on it.
    auto shot = readPng(dir / "win.png");
    REQUIRE(shot);
    CHECK(shot->width == 320);
    double sum = 0.0;
    for (size_t i = 0; i < shot->rgba.size(); i += 4)
        sum += shot->rgba[i] + shot->rgba[i + 1] + shot->rgba[i + 2];
    CHECK(sum / (shot->rgba.size() / 4) > 10.0);
    CHECK(overlayPixels(dir / "win.png") > 100);
    // The host's own window played while it streamed: its local view has frames too.
    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    CHECK(records(readJsonl(hosts[0]), "host_stream_frame").size() > 5);
}

TEST_CASE("stream session: lantern demo runs a host and thin peers and prints a table per peer") {
    const fs::path dir = sessionDir("demo");
    const auto r = runProgram(lanternProgram() + " demo --peers 2 --seconds 4 --headless --out " +
                              dir.string());
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(r.output.find("headless, as asked") != std::string::npos);
    for (const char* column :
         {"frames", "fps", "i2p p50", "i2p p95", "strm p50", "strm p95", "KB/frame", "drops"})
        CHECK_MESSAGE(r.output.find(column) != std::string::npos, column);
    // The session's table, then the telemetry report: the summary as `lantern report`
    // prints it, a row per peer in each (frames > 0).
    const size_t report_at = r.output.find("report (as `lantern report` prints it):");
    REQUIRE(report_at != std::string::npos);
    const std::regex row("\\n(bot[12]) +([0-9]+) +[0-9.]+ ");
    for (const std::string& part : {r.output.substr(0, report_at), r.output.substr(report_at)}) {
        int rows = 0;
        for (auto it = std::sregex_iterator(part.begin(), part.end(), row);
             it != std::sregex_iterator(); ++it) {
            ++rows;
            CHECK(std::stoi((*it)[2]) > 0);  // frames
        }
        CHECK(rows == 2);
    }
    CHECK(telemetryFiles(dir, "host").size() == 1);
    CHECK(telemetryFiles(dir, "peer").size() == 2);
    CHECK(r.output.find((dir / "host.log").string()) != std::string::npos);
    // The report's page and CSV beside the telemetry files, naming both peers.
    CHECK(r.output.find("age p50", report_at) != std::string::npos);
    CHECK(r.output.find("input-to-photon", report_at) != std::string::npos);
    std::ifstream page(dir / "report.html");
    REQUIRE_MESSAGE(page, (dir / "report.html").string() << " not written");
    std::stringstream html;
    html << page.rdbuf();
    CHECK(html.str().find("<svg id=\"plot-frame-time\"") != std::string::npos);
    for (const char* peer : {"bot1", "bot2"}) CHECK(html.str().find(peer) != std::string::npos);
    CHECK(fs::exists(dir / "report.csv"));
}

// DESIGN §7: decisions during play are predicted for the current views from the calibrated
// costs, scale first. Two 960x540 views are ~4.5x the pixels of the calibration's one
// 640x360 view, far over a CPU device's 33 ms budget, so the host must draw them smaller.
TEST_CASE(
    "stream session: views over the host's budget are drawn at the tier policy's scale, and the "
    "host says why") {
    const fs::path dir = sessionDir("tier-in-play");
    Process host(hostArgs(dir), dir / "host.log");
    REQUIRE(host.started());
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    std::vector<std::unique_ptr<Process>> peers;
    for (const char* name : {"A", "B"})
        peers.push_back(std::make_unique<Process>(
            joinArgs(port, dir, name, {"--bot", "--seconds", "5", "--size", "960x540"}),
            dir / (std::string(name) + ".log")));
    for (auto& p : peers) CHECK_MESSAGE(p->wait(60) == 0, p->log());
    host.signal(SIGINT);
    REQUIRE_MESSAGE(host.wait(30) == 0, host.log());

    const auto host_lines = readJsonl(telemetryFiles(dir, "host").at(0));
    const auto tiers = records(host_lines, "tier");
    REQUIRE(tiers.size() >= 2);
    CHECK(tiers[0]["workload"] == "1 view of 640x360");  // the start, before anyone joined
    REQUIRE_MESSAGE(tiers[0]["budget_ms"].get<double>() == doctest::Approx(1000.0 / 30.0),
                    "not a CPU device: this test needs lavapipe's budget");
    const auto& last = tiers.back();
    CHECK(last["workload"] == "2 views of 960x540");
    const double scale = last["policy_scale"].get<double>();
    CHECK(scale < 1.0);
    const bool fits = last["predicted_ms"].get<double>() <= last["budget_ms"].get<double>() + 1e-9;
    CHECK((fits || last["floor"] == 1));
    CHECK(host.log().find("tier raster at scale") != std::string::npos);
    CHECK(host.log().find("for 2 views of 960x540") != std::string::npos);
    // Each peer's frames arrive at the policy's size or below (the link may ask less).
    for (const char* name : {"A", "B"}) {
        const auto frames = records(readJsonl(peerFileNamed(dir, name)), "peer_frame");
        REQUIRE(!frames.empty());
        const auto& f = frames.back();
        CHECK(f["width"].get<double>() <= 960.0 * scale + 2.0);
        CHECK(f["height"].get<double>() <= 540.0 * scale + 2.0);
    }
}

TEST_SUITE_END();
