// tools/udp-relay: the delay/jitter relay of the network fault tests. Its DelayLine (pure),
// then the real binary on loopback: per-direction delay and jitter measured end to end,
// datagrams kept whole, order kept on request, queue and run time bounded, and addresses
// outside loopback and the tests' namespaces refused before anything is sent.
#include <doctest/doctest.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "../tools/udp-relay/DelayLine.h"
#include "FaultSession.h"
#include "UdpTestUtil.h"

using namespace lantern;
using namespace lantern::test;

namespace {

std::unique_ptr<Process> startRelay(const std::string& name, std::vector<std::string> args) {
    const fs::path dir = sessionDir("udp-relay-" + name);
    auto relay = std::make_unique<Process>(std::move(args), dir / "relay.log", relayProgram());
    REQUIRE_MESSAGE(relay->waitForLog("udp-relay: ", 10), relay->log());
    return relay;
}

// Datagram i: [index u32][client send us u64][echo send us u64] then a pattern of i.
std::vector<uint8_t> datagram(uint32_t i, uint64_t sent_us) {
    std::vector<uint8_t> d(20 + (i * 37) % 1400);
    std::memcpy(d.data(), &i, 4);
    std::memcpy(d.data() + 4, &sent_us, 8);
    for (size_t k = 20; k < d.size(); ++k) d[k] = uint8_t(i + k);
    return d;
}

bool intact(const std::vector<uint8_t>& d, uint32_t& index) {
    if (d.size() < 20) return false;
    std::memcpy(&index, d.data(), 4);
    if (d.size() != 20 + (index * 37) % 1400) return false;
    for (size_t k = 20; k < d.size(); ++k)
        if (d[k] != uint8_t(index + k)) return false;
    return true;
}

uint64_t stampAt(const std::vector<uint8_t>& d, size_t offset) {
    uint64_t v = 0;
    std::memcpy(&v, d.data() + offset, 8);
    return v;
}

}  // namespace

TEST_CASE("udp relay: DelayLine delays are seeded and within delay plus or minus jitter") {
    relay::DelayConfig c;
    c.delay_us = 50'000;
    c.jitter_us = 20'000;
    c.seed = 3;
    const auto releases = [](relay::DelayConfig config) {
        relay::DelayLine line(config);
        for (uint32_t i = 0; i < 1000; ++i) {
            const uint8_t b = uint8_t(i);
            REQUIRE(line.push(uint64_t(i) * 100, i, &b, 1));
        }
        std::vector<std::pair<uint64_t, uint64_t>> out;  // (release, arrival)
        relay::Held h;
        while (!line.empty()) {
            const uint64_t t = line.nextReleaseUs();
            REQUIRE(line.popDue(t, h));
            REQUIRE(h.bytes.size() == 1);
            CHECK(h.bytes[0] == uint8_t(h.client));
            out.push_back({t, h.arrived_us});
        }
        CHECK(line.stats().forwarded == 1000);
        return std::make_pair(out, line.stats().reordered);
    };
    const auto [a, reordered] = releases(c);
    uint64_t lo = UINT64_MAX, hi = 0;
    for (const auto& [release, arrival] : a) {
        lo = std::min(lo, release - arrival);
        hi = std::max(hi, release - arrival);
    }
    CHECK(lo >= 30'000);
    CHECK(hi <= 70'000);
    CHECK(lo < 31'000);  // the whole range is used
    CHECK(hi > 69'000);
    CHECK(reordered > 100);         // 0.1 ms apart with ±20 ms: most overtake
    CHECK(releases(c).first == a);  // the same seed, the same delays
    c.seed = 4;
    CHECK(releases(c).first != a);
    c.keep_order = true;
    const auto [ordered, none] = releases(c);
    CHECK(none == 0);
    for (size_t i = 1; i < ordered.size(); ++i) CHECK(ordered[i].second >= ordered[i - 1].second);
    // Bounds: datagrams and bytes.
    relay::DelayConfig small;
    small.max_datagrams = 10;
    small.max_bytes = 1000;
    relay::DelayLine line(small);
    const std::vector<uint8_t> big(600, 1), tiny(10, 2);
    CHECK(line.push(0, 0, big.data(), big.size()));
    CHECK_FALSE(line.push(0, 0, big.data(), big.size()));  // 1200 bytes > 1000
    for (int i = 0; i < 9; ++i) CHECK(line.push(0, 0, tiny.data(), tiny.size()));
    CHECK_FALSE(line.push(0, 0, tiny.data(), tiny.size()));  // the 11th
    CHECK(line.stats().dropped_full == 2);
}

TEST_CASE("udp relay: per-direction delay and jitter on loopback with every datagram whole") {
    UdpSocket target("127.0.0.1", 0), client("127.0.0.1", 0);
    REQUIRE(target.ok());
    REQUIRE(client.ok());
    const uint16_t port = test::freeLoopbackUdpPort();
    auto relay =
        startRelay("jitter", {"--listen", "127.0.0.1:" + std::to_string(port), "--to",
                              "127.0.0.1:" + std::to_string(target.port()), "--up-delay-ms", "50",
                              "--up-jitter-ms", "20", "--down-delay-ms", "10", "--down-jitter-ms",
                              "0", "--seed", "7", "--seconds", "30"});
    constexpr uint32_t kCount = 300;
    std::vector<double> up, down;
    std::vector<uint32_t> up_order, down_order;
    size_t broken = 0;
    uint32_t sent = 0;
    uint64_t next_send = nowMicros();
    const uint64_t deadline = nowMicros() + 10'000'000;
    std::vector<uint8_t> d;
    while (down.size() < kCount && nowMicros() < deadline) {
        if (sent < kCount && nowMicros() >= next_send) {
            client.sendTo("127.0.0.1", port, datagram(sent++, nowMicros()));
            next_send += 2000;
        }
        sockaddr_in from{};
        while (target.receive(d, 0, &from)) {
            uint32_t i = 0;
            if (!intact(d, i)) {
                ++broken;
                continue;
            }
            up.push_back(double(nowMicros() - stampAt(d, 4)) / 1000);
            up_order.push_back(i);
            const uint64_t echo = nowMicros();
            std::memcpy(d.data() + 12, &echo, 8);
            target.sendTo(from, d);
        }
        while (client.receive(d, 0)) {
            uint32_t i = 0;
            if (!intact(d, i)) {
                ++broken;
                continue;
            }
            down.push_back(double(nowMicros() - stampAt(d, 12)) / 1000);
            down_order.push_back(i);
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    relay->signal(SIGINT);
    REQUIRE(relay->wait(10) == 0);
    CHECK(broken == 0);
    REQUIRE(up.size() == kCount);
    REQUIRE(down.size() == kCount);
    const auto stats = [](const std::vector<double>& v) {
        double lo = 1e9, hi = 0, sum = 0;
        for (double x : v) lo = std::min(lo, x), hi = std::max(hi, x), sum += x;
        return std::array<double, 3>{lo, sum / double(v.size()), hi};
    };
    const auto [up_lo, up_mean, up_hi] = stats(up);
    const auto [down_lo, down_mean, down_hi] = stats(down);
    CAPTURE(up_lo);
    CAPTURE(up_mean);
    CAPTURE(up_hi);
    CAPTURE(down_lo);
    CAPTURE(down_mean);
    CAPTURE(down_hi);
    // Up: uniform in [30, 70] ms, plus scheduling on a busy machine (late, never early).
    CHECK(up_lo >= 29.5);
    CHECK(up_lo < 40);
    CHECK(up_hi > 60);
    CHECK(up_hi < 100);
    CHECK(up_mean > 46);
    CHECK(up_mean < 58);
    // Down: a constant 10 ms, so nothing overtakes on the way back.
    CHECK(down_lo >= 9.5);
    CHECK(down_mean < 18);
    size_t up_overtaken = 0, down_overtaken = 0;
    for (size_t i = 1; i < kCount; ++i) {
        up_overtaken += up_order[i] < up_order[i - 1];
        down_overtaken += down_order[i] < down_order[i - 1];
    }
    CHECK(up_overtaken > 10);  // 2 ms apart with ±20 ms of jitter
    // The way back keeps the order the datagrams arrived in at the relay.
    std::vector<uint32_t> echoed = up_order;
    CHECK(down_order == echoed);
    const auto counts = relayCounts(*relay);
    REQUIRE_MESSAGE(counts.is_object(), relay->log());
    CHECK(counts["up"]["forwarded"] == kCount);
    CHECK(counts["down"]["forwarded"] == kCount);
    CHECK(counts["up"]["dropped_full"] == 0);
    CHECK(counts["clients"] == 1);
}

TEST_CASE("udp relay: order kept with --keep-order and the queue and run time bounded") {
    UdpSocket target("127.0.0.1", 0), client("127.0.0.1", 0);
    REQUIRE(target.ok());
    const uint16_t port = test::freeLoopbackUdpPort();
    const uint64_t started = nowMicros();
    auto relay = startRelay(
        "bounded", {"--listen", "127.0.0.1:" + std::to_string(port), "--to",
                    "127.0.0.1:" + std::to_string(target.port()), "--delay-ms", "30", "--jitter-ms",
                    "20", "--keep-order", "--max-queue", "50", "--seconds", "3"});
    for (uint32_t i = 0; i < 40; ++i) {
        client.sendTo("127.0.0.1", port, datagram(i, nowMicros()));
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::vector<uint32_t> order;
    std::vector<uint8_t> d;
    while (target.receive(d, 300)) {
        uint32_t i = 0;
        REQUIRE(intact(d, i));
        order.push_back(i);
    }
    REQUIRE(order.size() == 40);
    for (size_t i = 1; i < order.size(); ++i) CHECK(order[i] == order[i - 1] + 1);
    // A burst of 200 faster than 30 ms: the relay holds at most 50 of them.
    const std::vector<uint8_t> small(20, 7);
    for (uint32_t i = 0; i < 200; ++i) client.sendTo("127.0.0.1", port, small);
    size_t burst = 0;
    while (target.receive(d, 300)) ++burst;
    CAPTURE(burst);
    CHECK(burst >= 40);
    CHECK(burst <= 60);
    // Nobody stops it: it ends by itself after --seconds.
    CHECK(relay->wait(8) == 0);
    CHECK(double(nowMicros() - started) / 1e6 < 7.0);
    const auto counts = relayCounts(*relay);
    REQUIRE_MESSAGE(counts.is_object(), relay->log());
    // What the kernel let through to the relay beyond the 50 it holds was dropped, counted.
    const auto& up = counts["up"];
    CHECK(up["forwarded"].get<int>() == 40 + int(burst));
    CHECK(up["dropped_full"].get<int>() == up["received"].get<int>() - up["forwarded"].get<int>());
    CHECK(up["dropped_full"].get<int>() >= 50);
    CHECK(counts["up"]["reordered"] == 0);
}

TEST_CASE("udp relay: addresses other than loopback and the tests' namespaces are refused") {
    const auto refused = [](std::vector<std::string> args, const std::string& why) {
        auto relay = std::make_unique<Process>(
            std::move(args), sessionDir("udp-relay-refused") / "relay.log", relayProgram());
        CHECK(relay->wait(10) == 2);
        CHECK_MESSAGE(relay->log().find(why) != std::string::npos, relay->log());
    };
    // In the machine's own namespace even the test range is refused: it could be routed out.
    refused({"--listen", "10.213.0.1:40000", "--to", "127.0.0.1:40001"},
            "refusing 10.213.0.1: 10.213/16 only on a test lab's lab0 link");
    refused({"--listen", "127.0.0.1:40000", "--to", "198.51.100.7:40001"}, "refusing 198.51.100.7");
    refused({"--listen", "0.0.0.0:40000", "--to", "127.0.0.1:40001"}, "refusing 0.0.0.0");
    refused({"--listen", "127.0.0.1:40000"}, "--listen and --to are required");
    refused({"--listen", "127.0.0.1:40000", "--to", "127.0.0.1:40001", "--seconds", "0"},
            "--seconds must be at least 1");
    refused({"--listen", "127.0.0.1:40000", "--to", "localhost"}, "is not IPV4:PORT");
    // Inside a test namespace the test range is allowed (when namespaces are permitted).
    if (!netnsProbe().ok) {
        MESSAGE("namespaces not permitted (" << netnsProbe().reason
                                             << "): the in-namespace part is not run");
        return;
    }
    auto made = NetLab::create(1);
    REQUIRE_MESSAGE(made, (made ? "" : made.error()));
    const NetLab& lab = **made;
    Process inside({"netns", "exec", lab.ns(0), relayProgram(), "--listen",
                    lab.address(0) + ":40000", "--to", lab.address(0) + ":40001", "--seconds", "1"},
                   sessionDir("udp-relay-inside") / "relay.log", ipProgram());
    CHECK_MESSAGE(inside.wait(10) == 0, inside.log());
}
