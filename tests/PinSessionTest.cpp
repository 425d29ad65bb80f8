// Integration, headless on loopback (issue 12, "Security"): real `lantern host`, `join` and
// `play` processes with --pin. The right PIN joins and plays; a wrong PIN, a missing PIN
// and a PIN at an open host are refused with the reason on both sides (the host's stderr
// and telemetry, the peer's exit status and message); wrong PINs from one address are
// rate limited; a play peer with a wrong PIN leaves with status 4; both sides say once
// whether the session is open; the PIN is never in a telemetry file.
#include <fstream>
#include <iterator>

#include "PlayTestUtil.h"
#include "SessionTestUtil.h"

using namespace lantern;
using namespace lantern::test;

namespace {

std::string slurp(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

// The `security` records of every telemetry file of `role` in `dir`.
std::vector<std::string> securityModes(const fs::path& dir, const std::string& role) {
    std::vector<std::string> modes;
    for (const auto& f : telemetryFiles(dir, role))
        for (const auto& r : records(readJsonl(f), "security"))
            modes.push_back(r.value("mode", ""));
    return modes;
}

}  // namespace

TEST_CASE("pin session: the right PIN plays, wrong and missing PINs are refused and rate limited") {
    const fs::path dir = sessionDir("pin-host");
    const std::string pin = "48213";
    Process host(hostArgs(dir, {"--pin", pin}), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    CHECK(host.log().find("PIN set") != std::string::npos);

    // The right PIN joins and is shown frames.
    Process good(joinArgs(port, dir, "good", {"--pin", pin, "--seconds", "2", "--size", "256x144"}),
                 dir / "good.log");
    CHECK_MESSAGE(good.wait(60) == 0, good.log());
    CHECK_MESSAGE(good.log().find("welcome: player") != std::string::npos, good.log());
    CHECK(host.waitForLog("joined good", 10));

    // No PIN at a PIN host: refused, the peer says why and exits 1; not counted as a guess.
    Process none(joinArgs(port, dir, "nopin", {"--seconds", "20"}), dir / "none.log");
    CHECK_MESSAGE(none.wait(30) == 1, none.log());
    CHECK_MESSAGE(none.log().find("the host refused: this session needs a PIN: join with --pin") !=
                      std::string::npos,
                  none.log());
    CHECK(none.log().find("no --pin: this session is open") != std::string::npos);

    // Wrong PINs: each refused on both sides; after three, even the right one is refused.
    for (const std::string wrong : {"1111", "2222", "3333"}) {
        Process bad(joinArgs(port, dir, "bad" + wrong, {"--pin", wrong, "--seconds", "20"}),
                    dir / ("bad" + wrong + ".log"));
        CHECK_MESSAGE(bad.wait(30) == 1, bad.log());
        CHECK_MESSAGE(bad.log().find("not admitted by 127.0.0.1:" + std::to_string(port) +
                                     ": the host refused: wrong PIN") != std::string::npos,
                      bad.log());
        CHECK(bad.log().find("welcome") == std::string::npos);
    }
    Process late(joinArgs(port, dir, "late", {"--pin", pin, "--seconds", "20"}), dir / "late.log");
    CHECK_MESSAGE(late.wait(30) == 1, late.log());
    CHECK_MESSAGE(late.log().find("too many wrong PINs from this address") != std::string::npos,
                  late.log());

    host.signal(SIGINT);
    CHECK_MESSAGE(host.wait(30) == 0, host.log());
    const std::string log = host.log();
    CHECK_MESSAGE(log.find("the peer has no PIN") != std::string::npos, log);
    size_t wrong_lines = 0;
    for (size_t at = log.find("wrong PIN (the peer's key confirmation did not verify)");
         at != std::string::npos; at = log.find("wrong PIN (the peer's", at + 1))
        ++wrong_lines;
    CHECK(wrong_lines == 3);
    CHECK(log.find("too many wrong PINs from 127.0.0.1: refused for another") != std::string::npos);
    CHECK(log.find("refused peer ") != std::string::npos);

    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    const auto lines = readJsonl(hosts[0]);
    const auto refused = records(lines, "peer_refused");
    size_t auth_refusals = 0;
    for (const auto& r : refused) auth_refusals += r.value("refuse", "") == "auth_failed";
    CHECK(auth_refusals == 5);  // no PIN, 3 wrong, 1 rate limited
    CHECK(records(lines, "peer_joined").size() == 1);
    CHECK(securityModes(dir, "host") == std::vector<std::string>{"pin"});
    // The PIN is in no telemetry file (its digits are not a substring of any of them).
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".jsonl")
            CHECK_MESSAGE(slurp(e.path()).find(pin) == std::string::npos, e.path().string());
}

TEST_CASE("pin session: a PIN at an open host is refused and the open host says so once") {
    const fs::path dir = sessionDir("pin-open-host");
    Process host(hostArgs(dir), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    Process peer(joinArgs(port, dir, "pinned", {"--pin", "4821", "--seconds", "20"}),
                 dir / "peer.log");
    CHECK_MESSAGE(peer.wait(30) == 1, peer.log());
    CHECK_MESSAGE(
        peer.log().find("this session has no PIN: join without --pin") != std::string::npos,
        peer.log());
    host.signal(SIGINT);
    CHECK(host.wait(30) == 0);
    const std::string log = host.log();
    CHECK_MESSAGE(
        log.find("the peer has a PIN (--pin) but this session is open") != std::string::npos, log);
    size_t open_lines = 0;
    for (size_t at = log.find("no --pin: this session is open"); at != std::string::npos;
         at = log.find("no --pin: this session is open", at + 1))
        ++open_lines;
    CHECK(open_lines == 1);
    CHECK(securityModes(dir, "host") == std::vector<std::string>{"open"});
    CHECK(securityModes(dir, "peer") == std::vector<std::string>{"pin"});
}

TEST_CASE("pin session: --pin is checked at the command line") {
    const fs::path dir = sessionDir("pin-flag");
    for (const char* name : {"join", "host", "play"}) {
        const std::string cmd = name;
        std::vector<std::string> args = {cmd};
        if (cmd == "join") args.push_back("127.0.0.1:9");
        args.insert(args.end(), {"--headless", "--pin", "12a4"});
        Process p(args, dir / (cmd + ".log"));
        CHECK(p.wait(20) == 2);
        CHECK_MESSAGE(
            p.log().find("--pin: only digits 0-9, character 3 is not one") != std::string::npos,
            p.log());
    }
    Process shortPin({"join", "127.0.0.1:9", "--pin", "123"}, dir / "short.log");
    CHECK(shortPin.wait(20) == 2);
    CHECK(shortPin.log().find("--pin: expected 4 to 12 digits, got 3 characters") !=
          std::string::npos);
}

TEST_CASE("pin session: play peers with the right PIN play, a wrong PIN leaves with status 4") {
    session::PlayCluster c = playCluster("pin", 60);
    REQUIRE(c.start("A", member(300, {"--pin", "2468"})).ok());
    REQUIRE(c.start("B", member(100, {"--pin", "2468"})).ok());
    REQUIRE_MESSAGE(session::PlayCluster::waitUntil([&] { return following(c, "B", "A"); }, 60),
                    c.logs());
    REQUIRE_MESSAGE(session::PlayCluster::waitUntil([&] { return showing(c, "B", 0, 5); }, 60),
                    c.logs());
    REQUIRE(c.start("C", member(50, {"--pin", "1357"})).ok());
    session::PlayProcess* wrong = c.find("C");
    REQUIRE(wrong != nullptr);
    const int code = wrong->child->wait(60);
    CHECK_MESSAGE(code == 4, c.logs());
    const std::string log = wrong->child->log();
    CHECK_MESSAGE(log.find(": the host refused: wrong PIN") != std::string::npos, log);
    CHECK(log.find("not admitted to session") != std::string::npos);
    const auto codes = c.stopAll();
    for (size_t i = 0; i < 2; ++i) CHECK_MESSAGE(codes[i] == 0, c.logs());
    size_t a_security = 0;
    for (const auto& r : kindOf(c.records("A"), "security"))
        a_security += r.value("mode", "") == "pin";
    CHECK(a_security == 1);
}
