// Session security over real ENet on loopback (DESIGN §5): NetThreads with a PIN run the
// handshake and seal everything; a wrong PIN, a missing PIN and a PIN at an open host are
// refused with their reasons on both sides; replayed and bit-flipped packets are dropped
// and counted; Bye versus timeout comes from the authenticated Bye; wrong PINs from one
// address are rate limited. A raw Transport with its own SecureLink plays the attacker.
// Every wait is bounded.
#include <doctest/doctest.h>

#include <chrono>
#include <thread>

#include "NetTestUtil.h"
#include "NetThreadTestUtil.h"
#include "net/NetThread.h"

using namespace lantern::net;
using namespace lantern::net::test;
using namespace std::chrono_literals;

namespace {

uint64_t steadyUs() {
    return uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count());
}

size_t countKind(const std::vector<NetEvent>& seen, NetEvent::Kind kind) {
    size_t n = 0;
    for (const NetEvent& e : seen) n += e.kind == kind;
    return n;
}

std::unique_ptr<NetThread> server(const std::string& pin) {
    auto s =
        std::make_unique<NetThread>(TransportConfig{TransportRole::Server, "127.0.0.1", 0},
                                    &steadyUs, NetQueueLimits{}, SecurityConfig{pin, "friday"});
    std::string error;
    REQUIRE_MESSAGE(s->start(error), error);
    return s;
}

std::unique_ptr<NetThread> client(uint16_t port, const std::string& pin) {
    auto c = std::make_unique<NetThread>(TransportConfig{TransportRole::Client, "127.0.0.1", port},
                                         &steadyUs, NetQueueLimits{}, SecurityConfig{pin, ""});
    std::string error;
    REQUIRE_MESSAGE(c->start(error), error);
    return c;
}

// A client that drives ENet itself: the handshake by the book, then whatever a test sends,
// replayed or tampered with, straight to the wire.
struct RawClient {
    std::unique_ptr<Transport> transport;
    SecureLink link;
    PeerId host = 0;
    bool established = false, disconnected = false;

    RawClient(uint16_t port, const std::string& pin) : link(SecureLink::client({pin, ""})) {
        std::string error;
        transport = Transport::create({TransportRole::Client, "127.0.0.1", port}, error);
        REQUIRE_MESSAGE(transport, error);
    }
    void pump(std::chrono::milliseconds limit, bool until_established = false) {
        const auto end = std::chrono::steady_clock::now() + limit;
        while (std::chrono::steady_clock::now() < end && !(until_established && established)) {
            transport->service(1, [this](TransportEvent&& e) {
                if (e.kind == TransportEvent::Kind::Connect) {
                    host = e.peer;
                    transport->send(host, Channel::Control, link.start());
                } else if (e.kind == TransportEvent::Kind::Receive) {
                    LinkStep s = link.receive(e.channel, e.bytes);
                    if (!s.reply.empty()) transport->send(host, Channel::Control, s.reply);
                    established = established || s.established;
                } else {
                    disconnected = true;
                }
            });
        }
    }
    void send(Channel channel, const std::vector<uint8_t>& bytes) {
        transport->send(host, channel, bytes);
        transport->flush();
    }
};

}  // namespace

TEST_CASE("net secure transport: the right PIN connects, and everything is sealed both ways") {
    auto host = server("4821");
    auto peer = client(host->port(), "4821");
    std::vector<NetEvent> hs, ps;
    REQUIRE(waitFor(*peer, ps, hasKind(NetEvent::Kind::Connect)));
    REQUIRE(waitFor(*host, hs, hasKind(NetEvent::Kind::Connect)));
    const PeerId at_host = findKind(hs, NetEvent::Kind::Connect)->peer;
    const PeerId at_peer = findKind(ps, NetEvent::Kind::Connect)->peer;
    const std::vector<uint8_t> hello = encode(sampleMessages()[0]);
    peer->send(at_peer, Channel::Control, hello);
    auto receives = [](const std::vector<NetEvent>& s) {
        return std::count_if(s.begin(), s.end(),
                             [](const NetEvent& e) { return e.kind == NetEvent::Kind::Receive; });
    };
    REQUIRE(waitFor(*host, hs, [&](const auto& s) { return receives(s) >= 1; }));
    CHECK(findKind(hs, NetEvent::Kind::Receive)->bytes == hello);  // the owner gets it plain
    // The largest FrameSlice, sealed, still goes as one unsequenced packet and arrives.
    FrameSlice slice = sampleSlice();
    slice.jpeg = fakeJpeg(kMaxSliceJpegBytes);
    const std::vector<uint8_t> big = encode(slice);
    REQUIRE(big.size() == kMaxSliceMessageBytes);
    host->send(at_host, Channel::Frames, big, 1);
    REQUIRE(waitFor(*peer, ps, [&](const auto& s) { return receives(s) >= 1; }));
    CHECK(findKind(ps, NetEvent::Kind::Receive)->bytes == big);
    CHECK(host->stats().auth_established == 1);
    CHECK(peer->stats().auth_established == 1);
    CHECK(host->stats().frame_bytes_sent == big.size() + kAeadOverheadBytes);
    for (size_t r = 0; r < kDropReasonCount; ++r) CHECK(host->stats().security_drops[r] == 0);
    CHECK(findKind(hs, NetEvent::Kind::AuthFailed) == nullptr);
}

TEST_CASE("net secure transport: a wrong PIN is refused on both sides and nothing is delivered") {
    auto host = server("4821");
    auto peer = client(host->port(), "1234");
    std::vector<NetEvent> hs, ps;
    REQUIRE(waitFor(*peer, ps, hasKind(NetEvent::Kind::Disconnect)));
    REQUIRE(waitFor(*host, hs, hasKind(NetEvent::Kind::Disconnect)));
    const NetEvent* pf = findKind(ps, NetEvent::Kind::AuthFailed);
    REQUIRE(pf != nullptr);
    CHECK(pf->detail == "the host refused: wrong PIN");
    CHECK(findKind(ps, NetEvent::Kind::Connect) == nullptr);  // the owner never saw a link
    const NetEvent* hf = findKind(hs, NetEvent::Kind::AuthFailed);
    REQUIRE(hf != nullptr);
    CHECK(hf->detail.find("wrong PIN") != std::string::npos);
    CHECK(hf->address.rfind("127.0.0.1:", 0) == 0);
    CHECK(findKind(hs, NetEvent::Kind::Receive) == nullptr);
    CHECK(host->stats().auth_failed == 1);
}

TEST_CASE("net secure transport: no PIN at a PIN host, and a PIN at an open host, are refused") {
    SUBCASE("no PIN at a PIN host") {
        auto host = server("4821");
        auto peer = client(host->port(), "");
        std::vector<NetEvent> hs, ps;
        REQUIRE(waitFor(*peer, ps, hasKind(NetEvent::Kind::Connect)));
        peer->send(findKind(ps, NetEvent::Kind::Connect)->peer, Channel::Control,
                   encode(sampleMessages()[0]));
        // The open peer's owner reads the Refuse like any other.
        REQUIRE(waitFor(*peer, ps, hasKind(NetEvent::Kind::Receive)));
        const Decoded d = decode(findKind(ps, NetEvent::Kind::Receive)->bytes,
                                 Direction::HostToPeer, Channel::Control);
        REQUIRE(d.ok);
        CHECK(std::get<Refuse>(d.message).reason == RefuseReason::AuthFailed);
        CHECK(std::get<Refuse>(d.message).text == "this session needs a PIN: join with --pin");
        REQUIRE(waitFor(*host, hs, hasKind(NetEvent::Kind::AuthFailed)));
        CHECK(findKind(hs, NetEvent::Kind::AuthFailed)->detail.find("the peer has no PIN") !=
              std::string::npos);
        CHECK(findKind(hs, NetEvent::Kind::Receive) == nullptr);  // its Hello never applied
    }
    SUBCASE("a PIN at an open host") {
        auto host = server("");
        auto peer = client(host->port(), "4821");
        std::vector<NetEvent> hs, ps;
        REQUIRE(waitFor(*peer, ps, hasKind(NetEvent::Kind::AuthFailed)));
        CHECK(findKind(ps, NetEvent::Kind::AuthFailed)->detail ==
              "the host refused: this session has no PIN: join without --pin");
        REQUIRE(waitFor(*host, hs, hasKind(NetEvent::Kind::AuthFailed)));
        CHECK(findKind(hs, NetEvent::Kind::AuthFailed)->detail.find("this session is open") !=
              std::string::npos);
    }
}

TEST_CASE("net secure transport: replayed and bit-flipped packets are dropped and counted") {
    auto host = server("4821");
    RawClient raw(host->port(), "4821");
    raw.pump(3000ms, true);
    REQUIRE(raw.established);
    std::vector<NetEvent> hs;
    REQUIRE(waitFor(*host, hs, hasKind(NetEvent::Kind::Connect)));
    const std::vector<uint8_t> ping = encode(Ping{7, 1234});
    const std::vector<uint8_t> sealed = *raw.link.seal(Channel::Telemetry, ping);
    raw.send(Channel::Telemetry, sealed);
    raw.send(Channel::Telemetry, sealed);  // replayed
    std::vector<uint8_t> flipped = *raw.link.seal(Channel::Telemetry, ping);
    flipped[kSealCounterBytes + 3] ^= 0x10;  // in the ciphertext
    raw.send(Channel::Telemetry, flipped);
    std::vector<uint8_t> tag_flipped = *raw.link.seal(Channel::Telemetry, ping);
    tag_flipped.back() ^= 0x01;  // in the tag
    raw.send(Channel::Telemetry, tag_flipped);
    raw.send(Channel::Telemetry, ping);  // the same Ping in the clear
    raw.pump(300ms);
    REQUIRE(waitFor(*host, hs,
                    [](const auto& s) { return countKind(s, NetEvent::Kind::Dropped) >= 4; }));
    std::this_thread::sleep_for(100ms);
    waitFor(
        *host, hs, [](const auto&) { return false; }, 50ms);
    CHECK(countKind(hs, NetEvent::Kind::Receive) == 1);  // only the genuine one
    CHECK(findKind(hs, NetEvent::Kind::Receive)->bytes == ping);
    const NetStats st = host->stats();
    CHECK(st.security_drops[size_t(DropReason::Replayed)] == 1);
    CHECK(st.security_drops[size_t(DropReason::Forged)] == 3);  // 2 flipped + 1 plain
    size_t replayed = 0, forged = 0;
    for (const NetEvent& e : hs) {
        if (e.kind != NetEvent::Kind::Dropped) continue;
        replayed += e.drop == DropReason::Replayed;
        forged += e.drop == DropReason::Forged;
    }
    CHECK(replayed == 1);
    CHECK(forged == 3);
    CHECK(std::string(dropReasonName(DropReason::Replayed)) == "replayed");
    CHECK(std::string(dropReasonName(DropReason::Forged)) == "forged");
}

TEST_CASE("net secure transport: Bye versus timeout comes from the authenticated Bye") {
    SUBCASE("a sealed Bye, then the disconnect: bye") {
        auto host = server("4821");
        RawClient raw(host->port(), "4821");
        raw.pump(3000ms, true);
        REQUIRE(raw.established);
        raw.send(Channel::Control, *raw.link.seal(Channel::Control, encode(Bye{ByeReason::Quit})));
        raw.pump(50ms);
        raw.transport->disconnect(raw.host);
        raw.pump(300ms);
        std::vector<NetEvent> hs;
        REQUIRE(waitFor(*host, hs, hasKind(NetEvent::Kind::Disconnect)));
        CHECK(findKind(hs, NetEvent::Kind::Disconnect)->reason == DisconnectReason::Bye);
    }
    SUBCASE("ENet's disconnect alone (its data is not authenticated): timeout") {
        auto host = server("4821");
        RawClient raw(host->port(), "4821");
        raw.pump(3000ms, true);
        REQUIRE(raw.established);
        raw.transport->disconnect(raw.host);  // ENet says "bye" with its unauthenticated data
        raw.pump(300ms);
        std::vector<NetEvent> hs;
        REQUIRE(waitFor(*host, hs, hasKind(NetEvent::Kind::Disconnect)));
        CHECK(findKind(hs, NetEvent::Kind::Disconnect)->reason == DisconnectReason::Timeout);
    }
}

TEST_CASE("net secure transport: after 3 wrong PINs an address is refused, even the right one") {
    auto host = server("4821");
    for (int i = 0; i < 3; ++i) {
        auto wrong = client(host->port(), "000" + std::to_string(i));
        std::vector<NetEvent> ws;
        REQUIRE(waitFor(*wrong, ws, hasKind(NetEvent::Kind::AuthFailed)));
        CHECK(findKind(ws, NetEvent::Kind::AuthFailed)->detail == "the host refused: wrong PIN");
    }
    auto right = client(host->port(), "4821");
    std::vector<NetEvent> rs;
    REQUIRE(waitFor(*right, rs, hasKind(NetEvent::Kind::AuthFailed)));
    const std::string why = findKind(rs, NetEvent::Kind::AuthFailed)->detail;
    CHECK_MESSAGE(
        why.find("too many wrong PINs from this address: try again in 3") != std::string::npos,
        why);
    CHECK(findKind(rs, NetEvent::Kind::Connect) == nullptr);
    std::vector<NetEvent> hs;
    REQUIRE(waitFor(*host, hs,
                    [](const auto& s) { return countKind(s, NetEvent::Kind::AuthFailed) >= 4; }));
    CHECK(hs.size() > 0);
    bool named = false;
    for (const NetEvent& e : hs)
        named = named || e.detail.find("too many wrong PINs from 127.0.0.1") != std::string::npos;
    CHECK(named);
    CHECK(host->stats().auth_rate_limited == 1);
    CHECK(host->stats().auth_established == 0);
}
