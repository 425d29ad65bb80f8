// The namespace harness itself (NetNamespaces.h): nodes on a private bridge reach each other
// by unicast and broadcast and nothing else; loss and rate faults do what they say and go
// away when removed; nothing is left behind, and a crashed run's namespaces are cleaned up.
// Traffic: only between namespaces these tests made, bounded counts.
#include <signal.h>
#include <unistd.h>

#include <doctest/doctest.h>

#include <fstream>
#include <memory>
#include <regex>
#include <thread>

#include "NetNamespaces.h"
#include "UdpTestUtil.h"

using namespace lantern::test;

namespace {

constexpr uint16_t kTestPort = 47399;

// A socket opened in `node`'s namespace (it stays there whichever thread uses it).
std::unique_ptr<UdpSocket> socketIn(const NetLab& lab, uint32_t node, const std::string& address,
                                    uint16_t port, bool broadcast = false) {
    std::unique_ptr<UdpSocket> s;
    std::string error;
    const bool entered = lab.runIn(
        node, [&] { s = std::make_unique<UdpSocket>(address, port, broadcast); }, error);
    REQUIRE_MESSAGE(entered, error);
    REQUIRE_MESSAGE(s->ok(), "bind " << address << ":" << port << " in " << lab.ns(node));
    return s;
}

// The names of the links in this namespace (what a test must not add to the machine's).
std::string linkNames() {
    const std::string text = runCommand({"ip", "-o", "link", "show"}).output;
    std::string names;
    const std::regex name(R"((^|\n)\d+: ([^:@]+))");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), name);
         it != std::sregex_iterator(); ++it)
        names += (*it)[2].str() + " ";
    return names;
}

size_t drain(UdpSocket& s, int timeout_ms) {
    size_t n = 0;
    std::vector<uint8_t> d;
    while (s.receive(d, timeout_ms)) ++n;
    return n;
}

// Sends `count` datagrams of `size` bytes from tx to address:port, one per `gap_us`, while
// counting what rx receives; returns the count received.
size_t sendCount(UdpSocket& tx, UdpSocket& rx, const std::string& address, size_t count,
                 size_t size = 200, int gap_us = 200) {
    size_t received = 0;
    const std::vector<uint8_t> payload(size, 0x5a);
    for (size_t i = 0; i < count; ++i) {
        tx.sendTo(address, kTestPort, payload);
        received += drain(rx, 0);
        std::this_thread::sleep_for(std::chrono::microseconds(gap_us));
    }
    return received + drain(rx, 300);
}

}  // namespace

TEST_CASE(
    "netns lab: three namespaces on one bridge reach each other by unicast and broadcast and "
    "leave nothing behind") {
    if (!netnsSkipOrFail("netns lab")) return;
    const std::string root_links = linkNames();
    const std::string root_routes = runCommand({"ip", "-4", "route", "show"}).output;
    std::vector<std::string> names;
    {
        auto made = NetLab::create(3);
        REQUIRE_MESSAGE(made, (made ? "" : made.error()));
        NetLab& lab = **made;
        for (uint32_t i = 0; i < 3; ++i) names.push_back(lab.ns(i));
        names.push_back(lab.bridgeNs());
        // The machine's own namespace is untouched: no new link, no new route.
        CHECK(linkNames() == root_links);
        CHECK(runCommand({"ip", "-4", "route", "show"}).output == root_routes);
        CHECK(root_routes.find(lab.subnet().substr(0, 9)) == std::string::npos);
        for (uint32_t i = 0; i < 3; ++i) {
            const std::string addr = lab.run(i, {"ip", "-4", "-o", "addr", "show"}).output;
            CAPTURE(addr);
            CHECK(addr.find(lab.address(i) + "/24 brd " + lab.broadcast()) != std::string::npos);
            CHECK(addr.find("127.0.0.1/8") != std::string::npos);  // lo is up
            // No way out: only the lab's own subnet is routed.
            const std::string routes = lab.run(i, {"ip", "-4", "route", "show"}).output;
            CAPTURE(routes);
            CHECK(routes.find("default") == std::string::npos);
            CHECK(routes.find(lab.subnet()) != std::string::npos);
        }
        auto rx1 = socketIn(lab, 1, "0.0.0.0", kTestPort);
        auto rx2 = socketIn(lab, 2, "0.0.0.0", kTestPort);
        auto tx = socketIn(lab, 0, lab.address(0), 0, true);
        for (int i = 0; i < 5; ++i) {
            CHECK(tx->sendTo(lab.broadcast(), kTestPort, {uint8_t(i)}));
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        CHECK(drain(*rx1, 300) == 5);
        CHECK(drain(*rx2, 300) == 5);
        // Unicast from node 0 to node 2 reaches node 2 only.
        CHECK(tx->sendTo(lab.address(2), kTestPort, {42}));
        std::vector<uint8_t> got;
        sockaddr_in from{};
        REQUIRE(rx2->receive(got, 1000, &from));
        CHECK(got == std::vector<uint8_t>{42});
        char text[INET_ADDRSTRLEN] = {};
        inet_ntop(AF_INET, &from.sin_addr, text, sizeof text);
        CHECK(std::string(text) == lab.address(0));
        CHECK(drain(*rx1, 100) == 0);
        for (const std::string& n : names) CHECK(NetLab::listNamespaces(n).size() == 1);
    }
    for (const std::string& n : names) CHECK_MESSAGE(NetLab::listNamespaces(n).empty(), n);
    CHECK(linkNames() == root_links);
}

TEST_CASE("netns lab: namespaces of a run that died are removed by prefix and a live run's kept") {
    if (!netnsSkipOrFail("netns lab")) return;
    long pid_max = 4194304;
    std::ifstream("/proc/sys/kernel/pid_max") >> pid_max;
    const std::string dead = std::string(kNetLabPrefix) + std::to_string(pid_max + 1) + "x0-n0";
    const std::string live = std::string(kNetLabPrefix) + std::to_string(getpid()) + "x999-n0";
    for (const std::string& n : {dead, live})
        REQUIRE_MESSAGE(runCommand({"ip", "netns", "add", n}).code == 0, n);
    // Something the dead run left running inside: it goes with the namespace.
    const std::string started =
        runCommand({"sh", "-c", "ip netns exec " + dead + " sleep 60 >/dev/null 2>&1 & echo $!"})
            .output;
    const pid_t orphan = pid_t(std::strtol(started.c_str(), nullptr, 10));
    REQUIRE(orphan > 1);
    CHECK(NetLab::removeStale() >= 1);
    CHECK(NetLab::listNamespaces(dead).empty());
    bool gone = false;
    for (int i = 0; i < 250 && !gone; ++i) {  // up to 5 s: a loaded machine reaps slowly
        gone = kill(orphan, 0) != 0;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    CHECK(gone);
    CHECK(NetLab::listNamespaces(live).size() == 1);
    runCommand({"ip", "netns", "delete", live});
    CHECK(NetLab::listNamespaces(live).empty());
}

TEST_CASE("netns lab: an nftables rule drops about N percent of a node's packets until removed") {
    if (!netnsSkipOrFail("netns lab")) return;
    auto made = NetLab::create(2);
    REQUIRE_MESSAGE(made, (made ? "" : made.error()));
    NetLab& lab = **made;
    auto rx = socketIn(lab, 1, lab.address(1), kTestPort);
    auto tx = socketIn(lab, 0, lab.address(0), 0);
    CHECK(sendCount(*tx, *rx, lab.address(1), 200) == 200);  // a clean link first
    // 10 % on the receiver's way in: 2000 sent, 1800 expected (sd 13).
    REQUIRE(lab.setLoss(1, 10, LinkDirection::In));
    const size_t in = sendCount(*tx, *rx, lab.address(1), 2000);
    CAPTURE(in);
    CHECK(in >= 1700);
    CHECK(in <= 1900);
    CHECK(lab.lossDropped(1) >= int64_t(2000 - in));
    // 30 % on the sender's way out.
    REQUIRE(lab.clearLoss(1));
    REQUIRE(lab.setLoss(0, 30, LinkDirection::Out));
    const size_t out = sendCount(*tx, *rx, lab.address(1), 1000);
    CAPTURE(out);
    CHECK(out >= 620);
    CHECK(out <= 780);
    // Removed: nothing lost, and no table left.
    REQUIRE(lab.clearLoss(0));
    CHECK(lab.lossDropped(0) == -1);
    CHECK(lab.run(0, {"nft", "list", "ruleset"}).output.find("lantern_fault") == std::string::npos);
    CHECK(sendCount(*tx, *rx, lab.address(1), 500) == 500);
}

TEST_CASE("netns lab: a tc tbf qdisc caps a node's egress rate until removed") {
    if (!netnsSkipOrFail("netns lab")) return;
    auto made = NetLab::create(2);
    REQUIRE_MESSAGE(made, (made ? "" : made.error()));
    NetLab& lab = **made;
    auto rx = socketIn(lab, 1, lab.address(1), kTestPort);
    auto tx = socketIn(lab, 0, lab.address(0), 0);
    // Offer ~4 Mbit/s of 1200-byte datagrams for 2 s; measure what arrives after 0.5 s.
    const auto measureKbps = [&] {
        const std::vector<uint8_t> payload(1200, 0x33);
        const uint64_t start = nowMicros();
        uint64_t bytes = 0, next = start;
        std::vector<uint8_t> d;
        while (nowMicros() - start < 2'000'000) {
            if (nowMicros() >= next) {
                tx->sendTo(lab.address(1), kTestPort, payload);
                next += 2400;  // 1200 B per 2.4 ms = 4 Mbit/s
            }
            while (rx->receive(d, 0))
                if (nowMicros() - start >= 500'000) bytes += d.size();
            std::this_thread::sleep_for(std::chrono::microseconds(300));
        }
        return double(bytes) * 8 / 1.5 / 1000;
    };
    REQUIRE(lab.setRate(0, 2000, 16 * 1024, 50));
    const double capped = measureKbps();
    CAPTURE(capped);
    CAPTURE(lab.rateStats(0));
    // 2000 kbit/s counts Ethernet, IP and UDP headers: ~1930 kbit/s of payload.
    CHECK(capped >= 1500);
    CHECK(capped <= 2050);
    REQUIRE(lab.clearRate(0));
    CHECK(lab.rateStats(0).find("tbf") == std::string::npos);
    drain(*rx, 100);
    const double open = measureKbps();
    CAPTURE(open);
    CHECK(open >= 3500);
}
