// Integration, headless on loopback: what happens when things go wrong (DESIGN §9). A
// peer killed mid-stream is parked, gets its player back with its token, and is removed
// 10 s after it vanishes for good, while the other peer keeps streaming; a thin peer runs
// with no Vulkan driver and no Vulkan loader; garbage and forged input reach the host
// and are dropped and counted, and the host keeps serving.
#include <unistd.h>

#include <regex>

#include "SessionTestUtil.h"
#include "net/NetThread.h"
#include "net/Wire.h"
#include "telemetry/TelemetrySink.h"

using namespace lantern;
using namespace lantern::test;

namespace {

std::string tokenFrom(const std::string& log) {
    std::smatch m;
    if (std::regex_search(log, m, std::regex("rejoin token ([0-9a-f]{32})"))) return m[1];
    return {};
}

uint32_t playerFrom(const std::string& log) {
    std::smatch m;
    if (std::regex_search(log, m, std::regex("welcome: player ([0-9]+)")))
        return uint32_t(std::stoul(m[1]));
    return 0;
}

// The longest gap between two frames a peer presented, in seconds.
double longestGap(const fs::path& peer_file) {
    std::vector<uint64_t> shown;
    for (const auto& f : records(readJsonl(peer_file), "peer_frame"))
        if (f.value("shown", 0) == 1) shown.push_back(f["presented_us"].get<uint64_t>());
    std::sort(shown.begin(), shown.end());
    double gap = 0.0;
    for (size_t i = 1; i < shown.size(); ++i)
        gap = std::max(gap, double(shown[i] - shown[i - 1]) / 1e6);
    return shown.size() < 2 ? 1e9 : gap;
}

}  // namespace

// Real processes with timing assertions: ctest runs these alone (tests/README.md).
TEST_SUITE_BEGIN("multiprocess");

TEST_CASE("stream faults: a killed peer is parked, rejoins with its token, then is removed") {
    const fs::path dir = sessionDir("park-rejoin");
    Process host(hostArgs(dir), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    Process steady(joinArgs(port, dir, "steady", {"--bot", "--seconds", "26", "--size", "256x144"}),
                   dir / "steady.log");
    Process victim(joinArgs(port, dir, "victim", {"--bot", "--seed", "3", "--size", "256x144"}),
                   dir / "victim.log");
    REQUIRE_MESSAGE(victim.waitForLog("rejoin token", 30), victim.log());
    const std::string token = tokenFrom(victim.log());
    const uint32_t player = playerFrom(victim.log());
    REQUIRE(token.size() == 32);
    std::this_thread::sleep_for(std::chrono::seconds(2));
    victim.signal(SIGKILL);  // no Bye: the host sees a timeout
    CHECK(victim.wait(5) == 128 + SIGKILL);
    REQUIRE_MESSAGE(
        host.waitForLog("left (timeout); player " + std::to_string(player) + " parked", 10),
        host.log());
    // Back within 10 s with the token: the same player.
    Process back(
        joinArgs(port, dir, "back",
                 {"--bot", "--seconds", "3", "--size", "256x144", "--rejoin-token", token}),
        dir / "back.log");
    REQUIRE_MESSAGE(back.wait(30) == 0, back.log());
    CHECK(playerFrom(back.log()) == player);
    CHECK(host.log().find("rejoined back") != std::string::npos);
    // It leaves again (a clean Bye this time) and does not come back: removed after 10 s.
    REQUIRE_MESSAGE(host.waitForLog("left (bye); player " + std::to_string(player) + " parked", 10),
                    host.log());
    REQUIRE_MESSAGE(host.waitForLog("player " + std::to_string(player) + " (back) removed", 15),
                    host.log());
    // A token of a removed player is worth nothing: a new player.
    Process late(joinArgs(port, dir, "late",
                          {"--seconds", "1", "--size", "256x144", "--rejoin-token", token}),
                 dir / "late.log");
    CHECK_MESSAGE(late.wait(30) == 0, late.log());
    CHECK(playerFrom(late.log()) != player);
    CHECK_MESSAGE(steady.wait(40) == 0, steady.log());
    host.signal(SIGINT);
    CHECK(host.wait(30) == 0);
    // The other peer kept streaming through all of it.
    for (const auto& f : telemetryFiles(dir, "peer")) {
        const auto role = records(readJsonl(f), "role");
        if (role.empty() || role[0].value("name", "") != "steady") continue;
        const auto exit = records(readJsonl(f), "peer_exit");
        REQUIRE(exit.size() == 1);
        CHECK(exit[0]["frames_shown"].get<int>() > 40);
        CHECK(longestGap(f) < 2.0);
    }
    // The rejoin token is a bearer secret: on the user's terminal once, in no telemetry.
    size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".jsonl") continue;
        ++files;
        std::ifstream in(e.path(), std::ios::binary);
        const std::string text((std::istreambuf_iterator<char>(in)), {});
        CHECK_MESSAGE(text.find(token) == std::string::npos, e.path().string());
    }
    CHECK(files >= 5);  // host, steady, victim, back, late
}

TEST_CASE("stream faults: a thin peer needs no Vulkan driver and no Vulkan loader") {
    if (geteuid() != 0 || std::system("command -v unshare >/dev/null 2>&1") != 0) {
        FAIL("this test hides libvulkan in a private mount namespace: it needs root and unshare");
    }
    const fs::path dir = sessionDir("no-vulkan");
    Process host(hostArgs(dir), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    // In a private mount namespace, every Vulkan loader and ICD file is covered up.
    std::string hide;
    for (const char* d :
         {"/usr/lib/x86_64-linux-gnu", "/usr/lib", "/lib/x86_64-linux-gnu", "/usr/local/lib"}) {
        for (const char* n : {"libvulkan.so.1", "libvulkan.so"}) {
            const fs::path p = fs::path(d) / n;
            if (fs::exists(p)) hide += "mount --bind /dev/null " + p.string() + " && ";
        }
    }
    for (const char* d : {"/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d"})
        if (fs::exists(d)) hide += std::string("mount -t tmpfs none ") + d + " && ";
    const std::string script =
        hide + "( " + lanternProgram() + " caps; echo caps-exit=$? ) && exec " + lanternProgram() +
        " join 127.0.0.1:" + std::to_string(port) +
        " --headless --bot --seconds 4 --size 256x144 --name novk --telemetry-dir " + dir.string();
    Process peer({"--mount", "--propagation", "private", "sh", "-c", script}, dir / "novk.log",
                 "/usr/bin/unshare");
    const int code = peer.wait(60);
    const std::string log = peer.log();
    // The covering worked (caps cannot find a loader) and the thin peer still played.
    CHECK_MESSAGE(log.find("caps-exit=0") == std::string::npos, log);
    CHECK_MESSAGE(log.find("Vulkan") != std::string::npos, log);
    REQUIRE_MESSAGE(code == 0, log);
    CHECK(log.find("frames shown") != std::string::npos);
    host.signal(SIGINT);
    host.wait(30);
    bool found = false;
    for (const auto& f : telemetryFiles(dir, "peer")) {
        const auto exit = records(readJsonl(f), "peer_exit");
        if (exit.empty()) continue;
        found = true;
        CHECK(exit[0]["frames_shown"].get<int>() > 3);
    }
    CHECK(found);
}

TEST_CASE(
    "stream faults: garbage and forged input are dropped and counted, the host keeps serving") {
    const fs::path dir = sessionDir("garbage");
    Process host(hostArgs(dir), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    Process honest(joinArgs(port, dir, "honest", {"--seconds", "6", "--size", "256x144"}),
                   dir / "honest.log");
    REQUIRE_MESSAGE(honest.waitForLog("welcome", 30), honest.log());
    // A rogue client: random bytes, a FrameSlice (wrong direction), an Input before any
    // Hello (no authority), a Hello with a bad view size, then a bad-version Hello.
    net::TransportConfig config;
    config.role = net::TransportRole::Client;
    config.port = port;
    net::NetThread rogue(config, &telemetry::steadyMicros);
    std::string error;
    REQUIRE_MESSAGE(rogue.start(error), error);
    net::PeerId host_peer = 0;
    for (int i = 0; i < 400 && host_peer == 0; ++i) {
        net::NetEvent e;
        while (rogue.poll(e))
            if (e.kind == net::NetEvent::Kind::Connect) host_peer = e.peer;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    REQUIRE(host_peer != 0);
    uint32_t seed = 12345;
    for (int i = 0; i < 200; ++i) {
        std::vector<uint8_t> junk(1 + (seed % 300));
        for (auto& b : junk) b = uint8_t((seed = seed * 1103515245u + 12345u) >> 16);
        rogue.send(host_peer, net::Channel(i % 4), std::move(junk));
    }
    net::Input forged;
    forged.sequence = 1;
    forged.count = 1;
    forged.samples[0].move_y = 32767;
    rogue.send(host_peer, net::Channel::Input, net::encode(forged));
    rogue.send(host_peer, net::Channel::Frames, net::encode(net::Ping{1, 2}));  // wrong channel
    std::vector<uint8_t> bad_version =
        net::encode(net::Hello{net::kProtocolVersion, "old", 320, 180, 1.7f, false, {}});
    REQUIRE(bad_version.size() > 6);
    bad_version[4] = 7;  // header version 7
    rogue.send(host_peer, net::Channel::Control, std::move(bad_version));
    // The host answers the old-version Hello with a Refuse that names both versions.
    std::string refuse_text;
    for (int i = 0; i < 200 && refuse_text.empty(); ++i) {
        net::NetEvent e;
        while (rogue.poll(e)) {
            if (e.kind != net::NetEvent::Kind::Receive) continue;
            net::Decoded d = net::decode(e.bytes, net::Direction::HostToPeer, e.channel);
            if (auto* r = std::get_if<net::Refuse>(&d.message)) refuse_text = r->text;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    CHECK(refuse_text == "peer speaks 7, host speaks " + std::to_string(net::kProtocolVersion));
    rogue.stop();
    CHECK_MESSAGE(honest.wait(30) == 0, honest.log());
    // A window larger than the host's largest view gets the largest view of its aspect.
    Process wide(joinArgs(port, dir, "wide", {"--seconds", "1", "--size", "1920x800"}),
                 dir / "wide.log");
    CHECK_MESSAGE(wide.wait(30) == 0, wide.log());
    CHECK_MESSAGE(wide.log().find("at 1280x533") != std::string::npos, wide.log());
    // Ctrl-C on a thin peer: a clean exit, and the host hears a Bye (not a timeout).
    Process interrupted(joinArgs(port, dir, "ctrlc", {"--size", "256x144"}), dir / "ctrlc.log");
    REQUIRE_MESSAGE(interrupted.waitForLog("welcome", 30), interrupted.log());
    interrupted.signal(SIGINT);
    CHECK_MESSAGE(interrupted.wait(20) == 0, interrupted.log());
    CHECK_MESSAGE(host.waitForLog("left (bye)", 10), host.log());
    host.signal(SIGINT);
    CHECK_MESSAGE(host.wait(30) == 0, host.log());
    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    const auto lines = readJsonl(hosts[0]);
    std::map<std::string, int> reasons;
    for (const auto& d : records(lines, "drop"))
        if (d.value("stage", "") == "receive") reasons[d.value("reason", "")] += 1;
    CHECK(reasons.size() >= 3);                        // several kinds of garbage, each named
    CHECK(reasons["before_welcome"] >= 1);             // the forged Input was not applied
    CHECK(records(lines, "peer_joined").size() == 3);  // honest, wide and ctrlc, not the rogue
    bool honest_seen = false;
    for (const auto& f : telemetryFiles(dir, "peer")) {
        const auto role = records(readJsonl(f), "role");
        if (role.empty() || role[0].value("name", "") != "honest") continue;
        honest_seen = true;
        CHECK(records(readJsonl(f), "peer_exit")[0]["frames_shown"].get<int>() > 5);
    }
    CHECK(honest_seen);
}

TEST_CASE(
    "stream faults: under --max-kbps the sent rate settles at 60-95 % of the cap, latency "
    "bounded") {
    const fs::path dir = sessionDir("max-kbps");
    constexpr double kCap = 400.0;
    // A small view at a steady 6 fps, which lavapipe holds even on a 2-core machine busy
    // with other tests: the sent rate then follows the controller, not render stalls.
    Process host(hostArgs(dir, {"--max-kbps", "400", "--fps", "6"}), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    Process peer(joinArgs(port, dir, "capped", {"--bot", "--seconds", "16", "--size", "640x360"}),
                 dir / "capped.log");
    REQUIRE_MESSAGE(peer.wait(60) == 0, peer.log());
    host.signal(SIGINT);
    REQUIRE(host.wait(30) == 0);
    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    const auto lines = readJsonl(hosts[0]);
    const auto net = records(lines, "net");
    REQUIRE(net.size() > 10);
    // Uncapped, this view at q90 and 6 fps is about 0.9 Mbit/s: the controller had to act.
    bool lowered = false;
    for (const auto& q : records(lines, "quality"))
        lowered = lowered || q["quality"].get<int>() < 90 || q["scale"].get<double>() < 1.0;
    CHECK(lowered);
    // After the first 6 s: the mean sent rate within 60-95 % of the cap, no window above it
    // by more than a burst.
    const uint64_t t0 = net.front()["t_us"].get<uint64_t>();
    double sum = 0.0;
    int n = 0;
    for (const auto& r : net) {
        if (r["t_us"].get<uint64_t>() - t0 < 6'000'000) continue;
        const double kbps = r["kbps_sent"].get<double>();
        CHECK(kbps < 1.15 * kCap);
        sum += kbps;
        ++n;
    }
    REQUIRE(n >= 10);
    const double mean = sum / n;
    CAPTURE(mean);
    CHECK(mean >= 0.60 * kCap);
    CHECK(mean <= 0.95 * kCap);
    // Bounded latency: what the cap costs is resolution and JPEG quality, not a queue.
    const auto peers = telemetryFiles(dir, "peer");
    REQUIRE(peers.size() == 1);
    const auto exit = records(readJsonl(peers[0]), "peer_exit");
    REQUIRE(exit.size() == 1);
    CHECK(exit[0]["age_p95_ms"].get<double>() < 250.0);
    CHECK(exit[0]["frames_shown"].get<int>() > 30);
}

TEST_CASE("stream faults: when the cap is lifted, quality recovers within 5 s") {
    const fs::path dir = sessionDir("cap-lifted");
    Process host(hostArgs(dir, {"--max-kbps", "250", "--fps", "6"}), dir / "host.log",
                 lanternProgram(), true);
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    Process peer(joinArgs(port, dir, "lifted", {"--bot", "--seconds", "20", "--size", "320x192"}),
                 dir / "lifted.log");
    REQUIRE_MESSAGE(peer.waitForLog("welcome", 30), peer.log());
    std::this_thread::sleep_for(std::chrono::seconds(9));
    REQUIRE(host.write("max-kbps 0"));  // the host's console: lift the cap
    REQUIRE_MESSAGE(host.waitForLog("max-kbps now 0", 5), host.log());
    REQUIRE_MESSAGE(peer.wait(60) == 0, peer.log());
    host.signal(SIGINT);
    REQUIRE(host.wait(30) == 0);
    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    const auto lines = readJsonl(hosts[0]);
    const auto config = records(lines, "config");
    REQUIRE(config.size() == 1);
    const uint64_t lifted = config[0]["t_us"].get<uint64_t>();
    // What a streamed frame looked like: its JPEG quality times its pixel share.
    const auto level = [](const nlohmann::json& r) {
        return r["quality"].get<double>() * r["scale"].get<double>() * r["scale"].get<double>();
    };
    double capped = 0.0, recovered = 0.0;
    int n_capped = 0, n_recovered = 0;
    for (const auto& f : records(lines, "host_stream_frame")) {
        const uint64_t t = f["t_us"].get<uint64_t>();
        if (t + 3'000'000 >= lifted && t < lifted) capped += level(f), ++n_capped;
        if (t >= lifted + 5'000'000) recovered += level(f), ++n_recovered;
    }
    REQUIRE(n_capped > 3);
    REQUIRE(n_recovered > 3);
    capped /= n_capped;
    recovered /= n_recovered;
    CAPTURE(capped);
    CAPTURE(recovered);
    // Under 250 kbit/s this view cannot go at q90, full size (about 0.9 Mbit/s): 5 s after
    // the cap is gone, every frame is back at (nearly) the top of the ladder.
    CHECK(capped < 70.0);
    CHECK(recovered >= 80.0);
}

TEST_SUITE_END();
