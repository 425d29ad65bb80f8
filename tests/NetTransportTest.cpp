// Transport and NetThread over real ENet on loopback: connect, channel modes, bounded
// queues (latest frame wins), Bye versus timeout, and the injected receive clock. Every
// wait is bounded (<= 5 s); the wall clock is read only here, to bound waits.
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "NetTestUtil.h"
#include "net/NetThread.h"

using namespace lantern::net;
using namespace lantern::net::test;
using namespace std::chrono_literals;

namespace {

std::atomic<uint64_t> g_fake_us{1'000'000};
Clock fakeClock() {
    return [] { return g_fake_us.load(); };
}

std::vector<uint8_t> counted(uint32_t n, size_t size = 8) {
    std::vector<uint8_t> b(size, 0xAB);
    for (int i = 0; i < 4; ++i) b[i] = uint8_t(n >> (8 * i));
    return b;
}
uint32_t countOf(const std::vector<uint8_t>& b) {
    return b.size() < 4 ? 0 : uint32_t(b[0] | b[1] << 8 | b[2] << 16 | uint32_t(b[3]) << 24);
}

// Polls `net` into `seen` until `done(seen)` or the time limit.
template <class Pred>
bool waitFor(NetThread& net, std::vector<NetEvent>& seen, Pred done,
             std::chrono::milliseconds limit = 3000ms) {
    auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
        NetEvent e;
        while (net.poll(e)) seen.push_back(std::move(e));
        if (done(seen)) return true;
        std::this_thread::sleep_for(1ms);
    }
    return done(seen);
}

const NetEvent* findKind(const std::vector<NetEvent>& seen, NetEvent::Kind kind) {
    for (const NetEvent& e : seen)
        if (e.kind == kind) return &e;
    return nullptr;
}
auto hasKind(NetEvent::Kind kind) {
    return [kind](const std::vector<NetEvent>& s) { return findKind(s, kind) != nullptr; };
}

// A server on 127.0.0.1, port 0, and a connected client; the peer ids each side got.
struct Pair {
    NetThread server;
    std::unique_ptr<NetThread> client;
    PeerId client_at_server = 0;
    PeerId server_at_client = 0;
    std::vector<NetEvent> server_seen, client_seen;

    explicit Pair(NetQueueLimits client_limits = {}, NetQueueLimits server_limits = {})
        : server({TransportRole::Server, "127.0.0.1", 0}, fakeClock(), server_limits) {
        std::string error;
        REQUIRE_MESSAGE(server.start(error), error);
        REQUIRE(server.port() != 0);
        client = std::make_unique<NetThread>(
            TransportConfig{TransportRole::Client, "127.0.0.1", server.port()}, fakeClock(),
            client_limits);
        REQUIRE_MESSAGE(client->start(error), error);
        REQUIRE(waitFor(server, server_seen, hasKind(NetEvent::Kind::Connect)));
        REQUIRE(waitFor(*client, client_seen, hasKind(NetEvent::Kind::Connect)));
        client_at_server = findKind(server_seen, NetEvent::Kind::Connect)->peer;
        server_at_client = findKind(client_seen, NetEvent::Kind::Connect)->peer;
        CHECK(findKind(server_seen, NetEvent::Kind::Connect)->address.rfind("127.0.0.1:", 0) == 0);
        server_seen.clear();
        client_seen.clear();
    }
};

size_t countReceives(const std::vector<NetEvent>& s, Channel channel) {
    size_t n = 0;
    for (const NetEvent& e : s) n += e.kind == NetEvent::Kind::Receive && e.channel == channel;
    return n;
}

}  // namespace

TEST_CASE("net transport: connect, control and frame round trip, injected clock") {
    Pair p;
    CHECK(p.client_at_server != 0);
    CHECK(p.server_at_client != 0);
    g_fake_us.store(42'000'000);
    CHECK(p.client->send(p.server_at_client, Channel::Control, counted(7)) == PushResult::Queued);
    CHECK(p.server.send(p.client_at_server, Channel::Frames, counted(9, 1100)) ==
          PushResult::Queued);
    REQUIRE(waitFor(p.server, p.server_seen, hasKind(NetEvent::Kind::Receive)));
    REQUIRE(waitFor(*p.client, p.client_seen, hasKind(NetEvent::Kind::Receive)));
    const NetEvent& at_server = *findKind(p.server_seen, NetEvent::Kind::Receive);
    CHECK(at_server.peer == p.client_at_server);
    CHECK(at_server.channel == Channel::Control);
    CHECK(at_server.bytes == counted(7));
    CHECK(at_server.receive_us == 42'000'000);  // the injected clock, not the wall clock
    const NetEvent& at_client = *findKind(p.client_seen, NetEvent::Kind::Receive);
    CHECK(at_client.channel == Channel::Frames);
    CHECK(at_client.bytes == counted(9, 1100));
    CHECK(at_client.receive_us == 42'000'000);
}

TEST_CASE("net transport: a real Hello goes through encode, the transport and decode") {
    Pair p;
    Hello hello{kProtocolVersion, "laptop", 1280, 720, 16.0f / 9.0f, true, token(1)};
    std::vector<uint8_t> bytes = encode(hello);
    REQUIRE(!bytes.empty());
    p.client->send(p.server_at_client, receiveRule(uint8_t(MessageType::Hello))->channel, bytes);
    REQUIRE(waitFor(p.server, p.server_seen, hasKind(NetEvent::Kind::Receive)));
    const NetEvent& e = *findKind(p.server_seen, NetEvent::Kind::Receive);
    Decoded d = decode(e.bytes, Direction::PeerToHost, e.channel);
    REQUIRE_MESSAGE(d.ok, d.error);
    CHECK(d.message == Message(hello));
}

TEST_CASE("net transport: 200 sequenced inputs arrive mostly and never out of order") {
    Pair p;
    constexpr uint32_t kCount = 200;
    for (uint32_t i = 1; i <= kCount; ++i) {
        p.client->send(p.server_at_client, Channel::Input, counted(i, 40));
        if (i % 20 == 0) std::this_thread::sleep_for(2ms);  // input rate, not a burst
    }
    waitFor(p.server, p.server_seen, [](const std::vector<NetEvent>& s) {
        return !s.empty() && countOf(s.back().bytes) == kCount;
    });
    size_t n = countReceives(p.server_seen, Channel::Input);
    CHECK(n >= kCount * 9 / 10);
    uint32_t last = 0;
    for (const NetEvent& e : p.server_seen) {
        CHECK(countOf(e.bytes) > last);  // sequenced: no older after newer
        last = countOf(e.bytes);
    }
}

TEST_CASE("net transport: a full queue keeps the latest frame per peer and counts drops") {
    PacketQueue<OutgoingPacket> q(4, 2);
    for (uint32_t i = 0; i < 4; ++i)
        CHECK(q.push({1, Channel::Frames, counted(i), false}, false) == PushResult::Queued);
    CHECK(q.push({1, Channel::Frames, counted(4), false}, false) == PushResult::ReplacedOlderFrame);
    CHECK(q.push({2, Channel::Frames, counted(5), false}, false) == PushResult::DroppedFull);
    CHECK(q.push({1, Channel::Telemetry, counted(6), false}, false) == PushResult::DroppedFull);
    CHECK(q.push({1, Channel::Control, counted(7), false}, true) == PushResult::Queued);
    CHECK(q.push({1, Channel::Control, counted(8), false}, true) == PushResult::Queued);
    CHECK(q.push({1, Channel::Control, counted(9), false}, true) == PushResult::ControlOverflow);
    std::vector<uint32_t> order;
    for (OutgoingPacket& o : q.drainAll()) order.push_back(countOf(o.bytes));
    CHECK(order == std::vector<uint32_t>{1, 2, 3, 4, 7, 8});

    // Through a NetThread: sending paused, 20 frames into an outgoing queue of 4.
    Pair p(NetQueueLimits{4, 256, 16});
    p.client->pauseSending(true);
    for (uint32_t i = 1; i <= 20; ++i)
        p.client->send(p.server_at_client, Channel::Frames, counted(i));
    CHECK(p.client->stats().out_frames_replaced == 16);
    p.client->pauseSending(false);
    waitFor(p.server, p.server_seen,
            [](const std::vector<NetEvent>& s) { return countReceives(s, Channel::Frames) == 4; });
    std::this_thread::sleep_for(50ms);  // anything more would be a bug
    waitFor(p.server, p.server_seen, [](const std::vector<NetEvent>&) { return true; });
    CHECK(countReceives(p.server_seen, Channel::Frames) <= 4);
    for (const NetEvent& e : p.server_seen) CHECK(countOf(e.bytes) >= 17);
}

TEST_CASE("net transport: a client that says bye is seen as bye") {
    {
        Pair p;
        p.client->stop();
        REQUIRE(waitFor(p.server, p.server_seen, hasKind(NetEvent::Kind::Disconnect), 2000ms));
        const NetEvent& e = *findKind(p.server_seen, NetEvent::Kind::Disconnect);
        CHECK(e.peer == p.client_at_server);
        CHECK(e.reason == DisconnectReason::Bye);
    }
}

TEST_CASE("net transport: a client that dies without a word times out") {
    {
        Pair p;
        auto start = std::chrono::steady_clock::now();
        p.client->abandon();
        REQUIRE(waitFor(p.server, p.server_seen, hasKind(NetEvent::Kind::Disconnect), 4000ms));
        auto took = std::chrono::steady_clock::now() - start;
        const NetEvent& e = *findKind(p.server_seen, NetEvent::Kind::Disconnect);
        CHECK(e.peer == p.client_at_server);
        CHECK(e.reason == DisconnectReason::Timeout);
        CHECK(took < 3000ms);
    }
}
