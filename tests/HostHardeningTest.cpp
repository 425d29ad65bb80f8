// Integration, headless on loopback (issue 12, "a host that strangers cannot stall"): a
// real `lantern host` against half-open CONNECTs, connections that never say Hello, a
// junk sender and a flooder; a host whose port is taken saying why; and `lantern join`
// refusing a name the wire would refuse.
// Traffic goes only to 127.0.0.1 (the half-open datagrams come from 127.0.0.2-3, which
// are loopback too), in bounded loops.
#include <cerrno>
#include <cstring>
#include <map>

#include "HalfOpenUtil.h"
#include "SessionTestUtil.h"
#include "net/NetThread.h"
#include "net/Wire.h"
#include "telemetry/TelemetrySink.h"

using namespace lantern;
using namespace lantern::test;
using namespace std::chrono_literals;

namespace {

// A connection from this process that says nothing unless told to.
struct Stranger {
    std::unique_ptr<net::NetThread> net;
    net::PeerId host = 0;
    bool disconnected = false;

    explicit Stranger(uint16_t port) {
        net::TransportConfig config;
        config.role = net::TransportRole::Client;
        config.port = port;
        net = std::make_unique<net::NetThread>(config, &telemetry::steadyMicros);
        std::string error;
        REQUIRE_MESSAGE(net->start(error), error);
    }
    void poll() {
        net::NetEvent e;
        while (net->poll(e)) {
            if (e.kind == net::NetEvent::Kind::Connect) host = e.peer;
            if (e.kind == net::NetEvent::Kind::Disconnect) disconnected = true;
        }
    }
    bool waitConnected(std::chrono::milliseconds limit = 5000ms) {
        const auto until = std::chrono::steady_clock::now() + limit;
        while (host == 0 && std::chrono::steady_clock::now() < until) {
            poll();
            std::this_thread::sleep_for(5ms);
        }
        return host != 0;
    }
};

bool allDisconnected(std::vector<std::unique_ptr<Stranger>>& strangers, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
        bool all = true;
        for (auto& s : strangers) {
            s->poll();
            all = all && s->disconnected;
        }
        if (all) return true;
        if (std::chrono::steady_clock::now() >= until) return false;
        std::this_thread::sleep_for(10ms);
    }
}

size_t countOf(const std::string& text, const std::string& needle) {
    size_t n = 0;
    for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1))
        ++n;
    return n;
}

}  // namespace

TEST_CASE("host hardening: half-open and silent connections do not keep an honest peer out") {
    const fs::path dir = sessionDir("harden-strangers");
    // Two seats: before this work, two silent connections (or two spoofed CONNECTs) held
    // both of ENet's slots and the honest peer heard nothing for ~31 s.
    Process host(hostArgs(dir, {"--max-peers", "2"}), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    HalfOpenConnects spoof;
    REQUIRE(spoof.send("127.0.0.2", port, 4));  // 2 held (per-address cap), for 1.5 s
    REQUIRE(spoof.send("127.0.0.3", port, 4));
    std::vector<std::unique_ptr<Stranger>> silent;
    for (int i = 0; i < 4; ++i) {
        silent.push_back(std::make_unique<Stranger>(port));
        REQUIRE(silent.back()->waitConnected());
    }
    Process honest(joinArgs(port, dir, "honest", {"--seconds", "2", "--size", "256x144"}),
                   dir / "honest.log");
    CHECK_MESSAGE(honest.wait(40) == 0, honest.log());
    CHECK(honest.log().find("welcome: player") != std::string::npos);
    // Two of the four silent ones went at once (more than two from 127.0.0.1 without a
    // Hello), the other two at the Hello deadline; each with its address and reason.
    REQUIRE_MESSAGE(allDisconnected(silent, 10), host.log());
    const std::string log = host.log();
    CHECK_MESSAGE(countOf(log, "without a Hello") == 2, log);
    CHECK_MESSAGE(countOf(log, "no Hello within 3000 ms of connecting") == 2, log);
    CHECK(countOf(log, "disconnected peer ") == 4);
    CHECK(log.find("(127.0.0.1:") != std::string::npos);
    // "Full" is the host's own answer, with its reason: the honest peer's seat is parked
    // (10 s), a second peer takes the other seat, and a third is refused in words (with
    // ENet slots equal to the seats it used to hear nothing at all).
    Process second(joinArgs(port, dir, "second", {"--seconds", "4", "--size", "256x144"}),
                   dir / "second.log");
    REQUIRE_MESSAGE(second.waitForLog("welcome: player", 30), second.log());
    Process third(joinArgs(port, dir, "third", {"--seconds", "1", "--size", "256x144"}),
                  dir / "third.log");
    CHECK_MESSAGE(third.wait(30) == 1, third.log());
    CHECK_MESSAGE(third.log().find("refused: host is full (2 thin peers, parked included)") !=
                      std::string::npos,
                  third.log());
    CHECK_MESSAGE(second.wait(30) == 0, second.log());
    host.signal(SIGINT);
    CHECK_MESSAGE(host.wait(30) == 0, host.log());
    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    const auto lines = readJsonl(hosts[0]);
    CHECK(records(lines, "peer_kicked").size() == 4);
    CHECK(records(lines, "peer_joined").size() == 2);
}

TEST_CASE(
    "host hardening: junk and floods are cut with a logged reason and telemetry stays small") {
    const fs::path dir = sessionDir("harden-flood");
    Process host(hostArgs(dir), dir / "host.log");
    const uint16_t port = listeningPort(host, 60);
    REQUIRE_MESSAGE(port != 0, host.log());
    // junk: ~1000 undecodable packets a second (under the 2000/s packet limit, over the
    // 250/s malformed one); flood: valid Pings as fast as the queue takes them.
    Stranger junk(port), flood(port);
    REQUIRE(junk.waitConnected());
    REQUIRE(flood.waitConnected());
    uint32_t seed = 777;
    uint64_t junk_sent = 0, pings_sent = 0;
    const auto start = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - start < 5s) {
        for (int i = 0; i < 10 && !junk.disconnected; ++i) {
            std::vector<uint8_t> bytes(12 + seed % 200);
            for (auto& b : bytes) b = uint8_t((seed = seed * 1103515245u + 12345u) >> 16);
            junk.net->send(junk.host, net::Channel::Telemetry, std::move(bytes));
            ++junk_sent;
        }
        for (int i = 0; i < 100 && !flood.disconnected; ++i) {
            flood.net->send(flood.host, net::Channel::Telemetry,
                            net::encode(net::Ping{uint32_t(i), 1}));
            ++pings_sent;
        }
        junk.poll();
        flood.poll();
        std::this_thread::sleep_for(10ms);
    }
    // After 5 s of it: both cut, and the host's telemetry is small (it was 26 MB).
    CHECK(junk.disconnected);
    CHECK(flood.disconnected);
    CAPTURE(junk_sent);
    CAPTURE(pings_sent);
    // The host's file is the only telemetry in `dir` so far (stdio may hold its last 4 KB).
    uint64_t bytes_after_5s = 0;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".jsonl") bytes_after_5s += fs::file_size(e.path());
    CHECK(bytes_after_5s < 200'000);
    const std::string log = host.log();
    CHECK_MESSAGE(log.find("malformed packets within 1 s (limit 250/s)") != std::string::npos, log);
    CHECK_MESSAGE(log.find("flood: ") != std::string::npos, log);
    CHECK(log.find("(limit 2000/s)") != std::string::npos);
    // The host still serves an honest peer.
    Process honest(joinArgs(port, dir, "honest", {"--seconds", "1", "--size", "256x144"}),
                   dir / "honest.log");
    CHECK_MESSAGE(honest.wait(40) == 0, honest.log());
    host.signal(SIGINT);
    CHECK_MESSAGE(host.wait(30) == 0, host.log());
    const auto hosts = telemetryFiles(dir, "host");
    REQUIRE(hosts.size() == 1);
    const auto lines = readJsonl(hosts[0]);
    const auto kicked = records(lines, "peer_kicked");
    REQUIRE(kicked.size() == 2);
    uint64_t junk_conn = 0;
    for (const auto& k : kicked)
        if (k.value("reason", "").find("malformed") != std::string::npos)
            junk_conn = k["conn"].get<uint64_t>();
    REQUIRE(junk_conn != 0);
    // The junk conn's drops: a few aggregated records, whose counts add up to the cut.
    uint64_t dropped = 0;
    size_t drop_records = 0;
    for (const auto& d : records(lines, "drop")) {
        if (d.value("conn", 0ull) != junk_conn) continue;
        ++drop_records;
        dropped += d.value("count", 0ull);
    }
    CHECK(dropped > 250);
    CHECK(drop_records <= 20);
}

TEST_CASE("host hardening: join refuses a --name with a tab or invalid UTF-8 naming the flag") {
    const fs::path dir = sessionDir("harden-name");
    // Port 9 (discard) is never contacted: the command line is checked first.
    for (const std::string& name : {std::string("a\tb"), std::string("a\xC3"),
                                    std::string("\xC0\xAF"), std::string("esc\x1B[0m")}) {
        CAPTURE(name);
        Process join({"join", "127.0.0.1:9", "--headless", "--name", name}, dir / "join.log");
        CHECK(join.wait(20) == 2);
        const std::string log = join.log();
        CHECK_MESSAGE(log.find("--name: ") != std::string::npos, log);
        CHECK(log.find("printable UTF-8") != std::string::npos);
        CHECK(log.find("connecting") == std::string::npos);
    }
    Process tab({"join", "127.0.0.1:9", "--name", "a\tb"}, dir / "tab.log");
    CHECK(tab.wait(20) == 2);
    CHECK(tab.log().find("control character U+0009") != std::string::npos);
}

TEST_CASE("host hardening: a host whose port is taken says why") {
    const fs::path dir = sessionDir("harden-port-in-use");
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    REQUIRE(fd >= 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    REQUIRE(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    REQUIRE(getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0);
    const uint16_t port = ntohs(a.sin_port);
    Process host({"host", "--headless", "--bind", "127.0.0.1", "--port", std::to_string(port),
                  "--telemetry-dir", dir.string()},
                 dir / "host.log");
    const int code = host.wait(90);
    close(fd);
    CHECK_MESSAGE(code == 1, host.log());
    CHECK_MESSAGE(host.log().find("127.0.0.1:" + std::to_string(port) + ": " +
                                  std::strerror(EADDRINUSE)) != std::string::npos,
                  host.log());
}
