// DiscoverySocket on real sockets, loopback only: these machines' real networks are not
// ours to broadcast on (MACHINE.md), so every socket here chooses `lo` and sends to
// 127.255.255.255 alone; the default interface set is resolved but never sent to.
#include <doctest/doctest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>

#include "net/DiscoverySocket.h"
#include "net/Election.h"

using namespace lantern::net;

namespace {

DiscoveryConfig loopbackOnly(uint16_t port) {
    DiscoveryConfig c;
    c.port = port;
    c.interfaces = {"lo"};
    return c;
}

// Receives until `want` datagrams arrived or 2 s passed (the socket itself never waits).
std::vector<Datagram> receiveSome(DiscoverySocket& s, size_t want) {
    std::vector<Datagram> got;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
        pollfd p{s.fd(), POLLIN, 0};
        if (::poll(&p, 1, 50) > 0) s.receive(got);
    }
    return got;
}

uint64_t nowUs() {
    return uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count());
}

std::vector<uint8_t> someBeacon(uint64_t id) {
    Beacon b;
    b.session = "socket-test";
    b.machine_id = id;
    return encodeBeacon(b);
}

}  // namespace

TEST_CASE("net DiscoverySocket: two sockets on one port both hear a loopback broadcast") {
    std::string error;
    auto a = DiscoverySocket::open(loopbackOnly(0), error);  // the kernel picks a free port
    REQUIRE_MESSAGE(a, error);
    auto b = DiscoverySocket::open(loopbackOnly(a->port()), error);
    REQUIRE_MESSAGE(b, error);
    CHECK(b->port() == a->port());
    REQUIRE(a->targets().size() == 1);
    CHECK(a->targets()[0].interface == "lo");
    CHECK(a->targets()[0].to.text() == "127.255.255.255:" + std::to_string(a->port()));

    const std::vector<uint8_t> bytes = someBeacon(42);
    CHECK(a->send(bytes, error) == 1);
    CHECK_MESSAGE(error.empty(), error);
    for (DiscoverySocket* s : {a.get(), b.get()}) {
        // The sender hears itself too: that is the self echo the Election ignores.
        const std::vector<Datagram> got = receiveSome(*s, 1);
        REQUIRE(got.size() == 1);
        CHECK(got[0].bytes == bytes);
        CHECK(got[0].from.ipText() == "127.0.0.1");
        CHECK(got[0].from.port == a->port());
    }
    CHECK(a->counters().sent == 1);
    CHECK(b->counters().received == 1);
}

TEST_CASE("net DiscoverySocket: receive takes a bounded number of datagrams per call") {
    std::string error;
    auto a = DiscoverySocket::open(loopbackOnly(0), error);
    REQUIRE_MESSAGE(a, error);
    auto b = DiscoverySocket::open(loopbackOnly(a->port()), error);
    REQUIRE_MESSAGE(b, error);
    const std::vector<uint8_t> bytes = someBeacon(7);
    for (int i = 0; i < 100; ++i) a->send(bytes, error);
    pollfd p{b->fd(), POLLIN, 0};
    REQUIRE(::poll(&p, 1, 2000) == 1);
    ::usleep(50'000);  // let the rest arrive
    std::vector<Datagram> got;
    CHECK(b->receive(got, 10) == 10);
    CHECK(got.size() == 10);
    size_t total = got.size();
    for (size_t n = 1; n > 0; total += n) n = b->receive(got, 10);
    CHECK(total == got.size());
    CHECK(total <= 100);
    CHECK(total >= 90);  // loopback loses little; the socket buffer holds 100 beacons
}

TEST_CASE("net DiscoverySocket: errors name the interface or the port and errno's text") {
    std::string error;
    CHECK(!DiscoverySocket::open({0, {"nosuch0"}}, error));
    CHECK_MESSAGE(error.find("discovery: no interface named 'nosuch0' (have: ") == 0, error);
    CHECK_MESSAGE(error.find("lo") != std::string::npos, error);

    // A socket without SO_REUSEADDR holds the port: binding it must fail and say why.
    const int holder = ::socket(AF_INET, SOCK_DGRAM, 0);
    REQUIRE(holder >= 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
    REQUIRE(::bind(holder, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
    socklen_t len = sizeof addr;
    REQUIRE(::getsockname(holder, reinterpret_cast<sockaddr*>(&addr), &len) == 0);
    const uint16_t port = ntohs(addr.sin_port);
    error.clear();
    CHECK(!DiscoverySocket::open(loopbackOnly(port), error));
    CHECK(error == "discovery: cannot bind UDP 0.0.0.0:" + std::to_string(port) + ": " +
                       std::strerror(EADDRINUSE));
    ::close(holder);
}

TEST_CASE("net DiscoverySocket: interface lists and the default set") {
    std::string error;
    CHECK(parseInterfaceList("lo", error) == std::vector<std::string>{"lo"});
    CHECK(parseInterfaceList("lo,eth0,lo", error) == std::vector<std::string>{"lo", "eth0"});
    CHECK(error.empty());
    CHECK(parseInterfaceList("all", error).empty());  // the default: every broadcast interface
    CHECK(error.empty());
    for (const char* bad : {"", "lo,", ",lo", "lo,,eth0", "averyveryverylongname0"}) {
        error.clear();
        CHECK(parseInterfaceList(bad, error).empty());
        CHECK_MESSAGE(error.find("discovery: ") == 0, bad);
    }
    // Resolved only, never sent to: the default includes loopback's 127.255.255.255.
    error.clear();
    const std::vector<BroadcastTarget> all = resolveBroadcastTargets({}, error);
    CHECK_MESSAGE(error.empty(), error);
    bool has_lo = false;
    for (const BroadcastTarget& t : all)
        has_lo |= t.interface == "lo" && t.to.ipText() == "127.255.255.255" && t.ifindex != 0;
    CHECK(has_lo);
}

TEST_CASE("net DiscoverySocket: two Elections over real loopback broadcast pick one host") {
    std::string error;
    auto a = DiscoverySocket::open(loopbackOnly(0), error);
    REQUIRE_MESSAGE(a, error);
    auto b = DiscoverySocket::open(loopbackOnly(a->port()), error);
    REQUIRE_MESSAGE(b, error);
    ElectionConfig ca, cb;
    ca.session = cb.session = "loopback-test-" + std::to_string(a->port());
    ca.machine_id = 0xA, ca.score = 10, ca.host_port = 47310;
    cb.machine_id = 0xB, cb.score = 20, cb.host_port = 47311;
    const uint64_t start = nowUs();
    Election ea(ca, start), eb(cb, start);
    std::vector<std::pair<DiscoverySocket*, Election*>> peers = {{a.get(), &ea}, {b.get(), &eb}};
    auto done = [&] {
        return eb.phase() == ElectionPhase::Hosting && ea.decision().kind == DecisionKind::Join;
    };
    while (!done() && nowUs() < start + 4'000'000) {
        for (auto [socket, election] : peers) {
            const uint64_t now = nowUs();
            std::vector<Datagram> got;
            socket->receive(got);
            for (const Datagram& d : got) election->onBeacon(d.bytes, d.from, now);
            election->step(now);
            if (auto beacon = election->beaconDue(now)) socket->send(encodeBeacon(*beacon), error);
        }
        ::usleep(5'000);
    }
    CHECK(eb.decision().kind == DecisionKind::Host);
    CHECK(ea.decision().kind == DecisionKind::Join);
    CHECK(ea.decision().host_id == 0xB);
    CHECK(ea.decision().address == "127.0.0.1");
    CHECK(ea.decision().port == 47311);
    CHECK(ea.counters().self_echo > 0);
}
