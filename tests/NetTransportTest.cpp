// Transport and NetThread over real ENet on loopback: connect, channel modes, bounded
// queues (latest frame wins), Bye versus timeout, and the injected receive clock. Every
// wait is bounded (<= 5 s); the wall clock is read only here, to bound waits.
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <sys/socket.h>

#include <cerrno>
#include <cstring>

#include "HalfOpenUtil.h"
#include "NetTestUtil.h"
#include "NetThreadTestUtil.h"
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

TEST_CASE("net transport: a packet queued while the net thread waits goes out at once") {
    // Both threads wait up to a minute between services when nothing arrives, so after the
    // handshake neither side's ENet timers send anything (no pings to end the client's
    // wait): only the wake that send() gives can put the packet on the wire within the 3 s
    // that waitFor allows. Without it the packet would sit in the queue for the minute.
    NetQueueLimits slow;
    slow.service_wait_ms = 60'000;
    Pair p(slow, slow);
    std::this_thread::sleep_for(20ms);  // the client's thread is back in its wait
    const NetStats before = p.client->stats();
    CHECK(p.client->send(p.server_at_client, Channel::Control, counted(11)) == PushResult::Queued);
    REQUIRE(waitFor(p.server, p.server_seen, hasKind(NetEvent::Kind::Receive)));
    CHECK(findKind(p.server_seen, NetEvent::Kind::Receive)->bytes == counted(11));
    const NetStats after = p.client->stats();
    CHECK(after.wakes > before.wakes);
    // One wake, one loop (the server's pings may add a few): not a minute of 1 kHz loops.
    CHECK(after.service_loops - before.service_loops < 20);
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

namespace {

size_t frameBytes(const std::vector<NetEvent>& s) {
    size_t n = 0;
    for (const NetEvent& e : s)
        if (e.kind == NetEvent::Kind::Receive && e.channel == Channel::Frames) n += e.bytes.size();
    return n;
}

// Everything received so far, without waiting for anything in particular.
void drain(NetThread& net, std::vector<NetEvent>& seen) {
    NetEvent e;
    while (net.poll(e)) seen.push_back(std::move(e));
}

}  // namespace

TEST_CASE("net transport: a paced peer gets at most rate x time + burst on the fake clock") {
    Pair p;
    g_fake_us.store(10'000'000);
    const uint64_t rate = 100'000;  // B/s; the burst is the 2-datagram floor, 2400 B
    p.server.setPacing(p.client_at_server, rate);
    CHECK(p.server.peerStats(p.client_at_server).pacing_bytes_per_second == rate);
    constexpr uint32_t kSlices = 40;
    for (uint32_t i = 1; i <= kSlices; ++i)
        p.server.send(p.client_at_server, Channel::Frames, counted(i, 1100), 7);
    const size_t cost = 1100 + kPacketOverheadBytes;
    uint64_t elapsed = 0;
    uint32_t expected = 0;
    while (expected < kSlices) {
        // Tokens earned so far (5 ms steps never fill the bucket past its burst).
        expected =
            std::min<uint32_t>(kSlices, uint32_t((2400 + rate * elapsed / 1'000'000) / cost));
        REQUIRE(waitFor(*p.client, p.client_seen, [&](const std::vector<NetEvent>& s) {
            return countReceives(s, Channel::Frames) >= expected;
        }));
        CHECK(countReceives(p.client_seen, Channel::Frames) == expected);
        CHECK(frameBytes(p.client_seen) <= rate * elapsed / 1'000'000 + 2400);
        elapsed += 5000;
        g_fake_us.store(10'000'000 + elapsed);
    }
    std::this_thread::sleep_for(20ms);  // the clock stands still: nothing more may come
    drain(*p.client, p.client_seen);
    CHECK(countReceives(p.client_seen, Channel::Frames) == kSlices);
    for (uint32_t i = 0; i < kSlices; ++i) CHECK(countOf(p.client_seen[i].bytes) == i + 1);
    PeerSendStats st = p.server.peerStats(p.client_at_server);
    CHECK(st.frame_packets_sent == kSlices);
    CHECK(st.frame_bytes_sent == kSlices * 1100);
    CHECK(st.pacing_queue_bytes == 0);
    CHECK(p.server.stats().frame_packets_sent == kSlices);
}

TEST_CASE("net transport: a newer frame supersedes waiting slices, unpaced peers unaffected") {
    Pair p;
    // A second, unpaced client of the same server.
    NetThread other({TransportRole::Client, "127.0.0.1", p.server.port()}, fakeClock());
    std::string error;
    REQUIRE_MESSAGE(other.start(error), error);
    std::vector<NetEvent> other_seen;
    REQUIRE(waitFor(other, other_seen, hasKind(NetEvent::Kind::Connect)));
    REQUIRE(waitFor(p.server, p.server_seen, hasKind(NetEvent::Kind::Connect)));
    PeerId other_at_server = findKind(p.server_seen, NetEvent::Kind::Connect)->peer;
    REQUIRE(other_at_server != p.client_at_server);
    other_seen.clear();

    g_fake_us.store(20'000'000);
    p.server.setPacing(p.client_at_server, 50'000);
    for (uint32_t i = 1; i <= 10; ++i) {  // frame 1: 10 slices, the burst lets 2 out
        p.server.send(p.client_at_server, Channel::Frames, counted(100 + i, 1100), 1);
        p.server.send(other_at_server, Channel::Frames, counted(100 + i, 1100), 1);
    }
    REQUIRE(waitFor(*p.client, p.client_seen, [](const std::vector<NetEvent>& s) {
        return countReceives(s, Channel::Frames) == 2;
    }));
    // The unpaced peer got all ten while the fake clock stood still.
    REQUIRE(waitFor(other, other_seen, [](const std::vector<NetEvent>& s) {
        return countReceives(s, Channel::Frames) == 10;
    }));
    PeerSendStats st = p.server.peerStats(p.client_at_server);
    CHECK(st.pacing_queue_packets == 8);
    CHECK(st.pacing_queue_bytes == 8 * 1100);
    g_fake_us.store(20'003'000);
    CHECK(p.server.peerStats(p.client_at_server).oldest_wait_us == 3000);
    CHECK(p.server.peerStats(other_at_server).pacing_queue_packets == 0);

    for (uint32_t i = 1; i <= 4; ++i)  // frame 2 makes frame 1's 8 waiting slices stale
        p.server.send(p.client_at_server, Channel::Frames, counted(200 + i, 1100), 2);
    for (int step = 0; step < 4; ++step) {  // 4 x 50 ms at 50 kB/s: room for all four
        g_fake_us.store(20'003'000 + 50'000 * uint64_t(step + 1));
        std::this_thread::sleep_for(5ms);
    }
    REQUIRE(waitFor(*p.client, p.client_seen, [](const std::vector<NetEvent>& s) {
        return countReceives(s, Channel::Frames) == 6;
    }));
    std::vector<uint32_t> got;
    for (const NetEvent& e : p.client_seen) got.push_back(countOf(e.bytes));
    CHECK(got == std::vector<uint32_t>{101, 102, 201, 202, 203, 204});
    st = p.server.peerStats(p.client_at_server);
    CHECK(st.pacer_superseded == 8);
    CHECK(st.frame_packets_sent == 6);
    CHECK(st.pacing_queue_bytes == 0);
    CHECK(p.server.peerStats(other_at_server).pacer_superseded == 0);
    CHECK(p.server.peerStats(other_at_server).frame_packets_sent == 10);
    CHECK(p.server.stats().pacer_superseded == 8);
    CHECK_FALSE(p.server.peerStats(9999).known);
}

TEST_CASE("net transport: a port in use is refused with the system's reason") {
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    REQUIRE(fd >= 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    REQUIRE(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    REQUIRE(getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0);
    const uint16_t port = ntohs(a.sin_port);
    std::string error;
    auto t = Transport::create({TransportRole::Server, "127.0.0.1", port}, error);
    close(fd);
    CHECK(t == nullptr);
    CAPTURE(error);
    CHECK(error.find("127.0.0.1:" + std::to_string(port)) != std::string::npos);
    CHECK(error.find(std::strerror(EADDRINUSE)) != std::string::npos);
    // The same through the net thread, as `lantern host` reports it.
    TransportConfig busy{TransportRole::Server, "127.0.0.1", 0};
    NetThread first(busy, fakeClock());
    REQUIRE_MESSAGE(first.start(error), error);
    busy.port = first.port();
    NetThread second(busy, fakeClock());
    CHECK(!second.start(error));
    CHECK(error.find(std::strerror(EADDRINUSE)) != std::string::npos);
}

TEST_CASE("net transport: spoofed half-open CONNECTs are capped per address and forgotten fast") {
    // Four slots. Eight CONNECTs from one address that never complete the handshake hold
    // at most two of them (the per-address cap), so a client gets in at once.
    TransportConfig config{TransportRole::Server, "127.0.0.1", 0};
    config.max_peers = 4;
    NetThread server(config, fakeClock());
    std::string error;
    REQUIRE_MESSAGE(server.start(error), error);
    lantern::test::HalfOpenConnects spoof;
    REQUIRE(spoof.send("127.0.0.2", server.port(), 8));
    std::this_thread::sleep_for(100ms);
    CHECK(server.stats().half_open_reset >= 2);
    auto start = std::chrono::steady_clock::now();
    NetThread first({TransportRole::Client, "127.0.0.1", server.port()}, fakeClock());
    REQUIRE_MESSAGE(first.start(error), error);
    std::vector<NetEvent> server_seen, first_seen, second_seen;
    REQUIRE(waitFor(first, first_seen, hasKind(NetEvent::Kind::Connect), 5000ms));
    // Before ENet's first CONNECT retransmit could have found a slot freed by a timeout.
    CHECK(std::chrono::steady_clock::now() - start < 1200ms);
    // Now every slot is taken: the client, two half-open from .2, one more from .3.
    // ENet's default would hold the half-open ones ~31 s; ours go after 1.5 s, and the
    // next client's retransmitted CONNECT gets in.
    REQUIRE(spoof.send("127.0.0.3", server.port(), 1));
    std::this_thread::sleep_for(50ms);
    start = std::chrono::steady_clock::now();
    NetThread second({TransportRole::Client, "127.0.0.1", server.port()}, fakeClock());
    REQUIRE_MESSAGE(second.start(error), error);
    REQUIRE(waitFor(second, second_seen, hasKind(NetEvent::Kind::Connect), 5000ms));
    CHECK(std::chrono::steady_clock::now() - start < 4500ms);
    // Only the two real clients ever showed up as connections.
    waitFor(server, server_seen, [](const std::vector<NetEvent>& s) {
        size_t n = 0;
        for (const NetEvent& e : s) n += e.kind == NetEvent::Kind::Connect;
        return n == 2;
    });
    size_t connects = 0;
    for (const NetEvent& e : server_seen) connects += e.kind == NetEvent::Kind::Connect;
    CHECK(connects == 2);
}

TEST_CASE("net transport: a peer over the receive limit is cut and its owner is told why") {
    NetQueueLimits server_limits;
    server_limits.incoming = 1024;
    server_limits.max_receive_per_second = 100;
    Pair p({}, server_limits);
    // The fake clock stands still: all of these fall in one second.
    for (uint32_t i = 1; i <= 300; ++i) {
        p.client->send(p.server_at_client, Channel::Telemetry, counted(i));
        if (i % 50 == 0) std::this_thread::sleep_for(2ms);
    }
    REQUIRE(waitFor(p.server, p.server_seen, hasKind(NetEvent::Kind::Flood)));
    const NetEvent& flood = *findKind(p.server_seen, NetEvent::Kind::Flood);
    CHECK(flood.peer == p.client_at_server);
    CHECK(flood.detail.find("limit 100/s") != std::string::npos);
    REQUIRE(waitFor(*p.client, p.client_seen, hasKind(NetEvent::Kind::Disconnect)));
    REQUIRE(waitFor(p.server, p.server_seen, hasKind(NetEvent::Kind::Disconnect)));
    CHECK(countReceives(p.server_seen, Channel::Telemetry) == 100);
    CHECK(p.server.stats().flood_cut == 1);
}
