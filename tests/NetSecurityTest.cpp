// Session security, pure parts with real libsodium: CPace key agreement, AEAD sealing and
// tampering, the replay window, the PIN guess limit, the handshake state machine (right,
// wrong, missing PIN, other session), PIN rules, and an offline attacker who has a recorded
// handshake and tries all 10 000 four-digit PINs (DESIGN §5).
#include <doctest/doctest.h>

#include <sodium.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "net/AuthLimiter.h"
#include "net/Cpace.h"
#include "net/SecureChannel.h"
#include "net/SecureLink.h"

using namespace lantern::net;

namespace {

CpaceContext contextFor(const std::string& pin, uint8_t nonce_seed = 1) {
    CpaceContext c;
    c.pin = pin;
    c.session = "friday";
    for (size_t i = 0; i < 16; ++i) {
        c.client_nonce[i] = uint8_t(nonce_seed + i);
        c.host_nonce[i] = uint8_t(0x80 + nonce_seed + i);
    }
    return c;
}

// Both sides of one exchange: each with its own PIN.
struct Exchange {
    CpaceShare client, host;
    std::optional<SessionKeys> client_keys, host_keys;
};
Exchange exchange(const std::string& client_pin, const std::string& host_pin) {
    REQUIRE(cryptoReady());
    const CpaceContext cc = contextFor(client_pin), hc = contextFor(host_pin);
    Exchange x;
    x.client = cpaceShare(cpaceGenerator(cc));
    x.host = cpaceShare(cpaceGenerator(hc));
    x.client_keys = cpaceKeys(x.client.secret, x.host.share, cc, x.client.share, x.host.share);
    x.host_keys = cpaceKeys(x.host.secret, x.client.share, hc, x.client.share, x.host.share);
    return x;
}

std::vector<uint8_t> helloBytes() {
    Hello h;
    h.name = "laptop";
    h.view_width = 640;
    h.view_height = 360;
    std::vector<uint8_t> b = encode(h);
    REQUIRE(!b.empty());
    return b;
}

std::vector<uint8_t> bytes(const char* text) {
    return std::vector<uint8_t>(text, text + std::strlen(text));
}

// A SecureLink pair run to the end of its handshake, passing replies both ways.
struct LinkPair {
    SecureLink client, host;
    std::string client_failure, host_failure;
    bool host_guess = false;
    std::vector<std::vector<uint8_t>> wire;  // every plain handshake packet, in order

    LinkPair(SecurityConfig c, SecurityConfig h)
        : client(SecureLink::client(c)), host(SecureLink::host(h)) {}

    // The client's first message, then replies until nobody has anything to say.
    void run(std::vector<uint8_t> first) {
        bool to_host = true;
        std::vector<uint8_t> packet = std::move(first);
        for (int i = 0; i < 8 && !packet.empty(); ++i) {
            wire.push_back(packet);
            LinkStep s = (to_host ? host : client).receive(Channel::Control, packet);
            if (!s.failure.empty()) {
                (to_host ? host_failure : client_failure) = s.failure;
                if (to_host) host_guess = s.wrong_guess;
            }
            packet = std::move(s.reply);
            // A failed client says nothing more; a host's Refuse still reaches the client.
            to_host = !to_host;
        }
    }
    void handshake() { run(client.start()); }
};

}  // namespace

TEST_CASE("net cpace: equal PINs agree on every key, different PINs on none") {
    const Exchange same = exchange("4821", "4821");
    REQUIRE(same.client_keys);
    REQUIRE(same.host_keys);
    CHECK(*same.client_keys == *same.host_keys);
    // Four different keys, none zero.
    const SessionKeys& k = *same.client_keys;
    CHECK(k.client_to_host != k.host_to_client);
    CHECK(k.client_confirm != k.host_confirm);
    CHECK(k.client_to_host != SessionKey{});
    // A fresh exchange with the same PIN: fresh keys (ephemeral scalars).
    const Exchange again = exchange("4821", "4821");
    CHECK(again.client_keys->client_to_host != k.client_to_host);

    const Exchange wrong = exchange("4821", "4822");
    REQUIRE(wrong.client_keys);
    REQUIRE(wrong.host_keys);
    CHECK(wrong.client_keys->client_to_host != wrong.host_keys->client_to_host);
    CHECK(wrong.client_keys->host_to_client != wrong.host_keys->host_to_client);
    CHECK(wrong.client_keys->client_confirm != wrong.host_keys->client_confirm);
    // So the confirmation tags differ and the host refuses.
    const AuthTag sent =
        confirmTag(wrong.client_keys->client_confirm, true, wrong.client.share, wrong.host.share);
    const AuthTag expected =
        confirmTag(wrong.host_keys->client_confirm, true, wrong.client.share, wrong.host.share);
    CHECK_FALSE(tagsEqual(sent, expected));
    CHECK(tagsEqual(sent, sent));
}

TEST_CASE("net cpace: the generator is bound to PIN, session, version and both nonces") {
    REQUIRE(cryptoReady());
    const CpaceContext base = contextFor("4821");
    const CpacePoint g = cpaceGenerator(base);
    CHECK(crypto_core_ristretto255_is_valid_point(g.data()) == 1);
    CHECK(cpaceGenerator(base) == g);  // deterministic
    CpaceContext c = base;
    c.pin = "4822";
    CHECK(cpaceGenerator(c) != g);
    c = base;
    c.session = "saturday";
    CHECK(cpaceGenerator(c) != g);
    c = base;
    c.version = uint16_t(kProtocolVersion + 1);
    CHECK(cpaceGenerator(c) != g);
    c = base;
    c.client_nonce[15] ^= 1;
    CHECK(cpaceGenerator(c) != g);
    c = base;
    c.host_nonce[0] ^= 1;
    CHECK(cpaceGenerator(c) != g);
}

TEST_CASE("net cpace: a share that is not a group element, or the identity, gives no keys") {
    const CpaceContext c = contextFor("4821");
    const CpaceShare mine = cpaceShare(cpaceGenerator(c));
    CpacePoint identity{};  // encodes the identity: K would be known to anyone
    CHECK_FALSE(cpaceKeys(mine.secret, identity, c, mine.share, identity));
    CpacePoint junk;
    junk.fill(0xFF);  // not a canonical encoding
    CHECK_FALSE(cpaceKeys(mine.secret, junk, c, mine.share, junk));
}

TEST_CASE("net seal: round trip, and a flipped bit, another channel or direction is forged") {
    SessionKey key{};
    randomBytes(key.data(), key.size());
    PacketSealer sealer(key, SealDirection::HostToClient);
    PacketOpener opener(key, SealDirection::HostToClient);
    const std::vector<uint8_t> text = bytes("a FrameSlice, say");
    const std::vector<uint8_t> sealed = sealer.seal(Channel::Frames, text);
    CHECK(sealed.size() == text.size() + kAeadOverheadBytes);
    CHECK(sealed[0] == 1);  // the explicit counter, little-endian, from 1
    // Nothing of the plaintext shows.
    CHECK(std::search(sealed.begin(), sealed.end(), text.begin(), text.begin() + 8) ==
          sealed.end());
    // Every single-bit flip, anywhere (counter, ciphertext, tag), is refused as forged and
    // leaves the window alone, so the real packet still opens afterwards.
    for (size_t byte = 0; byte < sealed.size(); ++byte) {
        for (int bit = 0; bit < 8; bit += 3) {
            std::vector<uint8_t> bad = sealed;
            bad[byte] ^= uint8_t(1u << bit);
            const Opened o = opener.open(Channel::Frames, bad);
            CAPTURE(byte);
            // A flipped counter bit may name a counter never sent (forged) or, for bit 0 of
            // byte 0, counter 0 (never valid: replayed/too old); either way it is dropped.
            CHECK(o.reason != DropReason::None);
            if (byte >= kSealCounterBytes) CHECK(o.reason == DropReason::Forged);
        }
    }
    // Moved to another channel: another nonce, so the tag fails.
    CHECK(opener.open(Channel::Control, sealed).reason == DropReason::Forged);
    // The other direction's opener (same key material, other nonce) refuses it too.
    PacketOpener other_direction(key, SealDirection::ClientToHost);
    CHECK(other_direction.open(Channel::Frames, sealed).reason == DropReason::Forged);
    // Another key (another connection) refuses it.
    SessionKey other{};
    randomBytes(other.data(), other.size());
    PacketOpener stranger(other, SealDirection::HostToClient);
    CHECK(stranger.open(Channel::Frames, sealed).reason == DropReason::Forged);
    // Too short to hold a counter and a tag.
    CHECK(opener.open(Channel::Frames, std::vector<uint8_t>(23, 0)).reason == DropReason::Forged);
    // The genuine packet opens once, and only once.
    const Opened ok = opener.open(Channel::Frames, sealed);
    REQUIRE(ok.reason == DropReason::None);
    CHECK(ok.plaintext == text);
    CHECK(opener.open(Channel::Frames, sealed).reason == DropReason::Replayed);
    // Counters are per channel: the first control packet is counter 1 as well.
    CHECK(sealer.nextCounter(Channel::Frames) == 2);
    CHECK(sealer.nextCounter(Channel::Control) == 1);
}

TEST_CASE("net replay window: in order, reordered within the window, duplicate, too old") {
    ReplayWindow w;
    using V = ReplayWindow::Verdict;
    CHECK(w.check(0) == V::TooOld);  // counters start at 1
    for (uint64_t c = 1; c <= 10; ++c) {
        REQUIRE(w.check(c) == V::Fresh);
        w.accept(c);
    }
    CHECK(w.check(10) == V::Duplicate);
    CHECK(w.check(3) == V::Duplicate);
    // Reordered: 20 before 15..19; each of them is still fresh once.
    w.accept(20);
    for (uint64_t c = 19; c >= 15; --c) {
        CHECK(w.check(c) == V::Fresh);
        w.accept(c);
        CHECK(w.check(c) == V::Duplicate);
    }
    CHECK(w.check(12) == V::Fresh);  // skipped, never seen: still acceptable
    // Slide far: the oldest 1024 are remembered, older ones are too old.
    w.accept(2000);
    CHECK(w.highest() == 2000);
    CHECK(w.check(2000 - ReplayWindow::kBits + 1) == V::Fresh);
    CHECK(w.check(2000 - ReplayWindow::kBits) == V::TooOld);
    CHECK(w.check(12) == V::TooOld);
    w.accept(1500);
    CHECK(w.check(1500) == V::Duplicate);
    // A slide of less than the window clears only the slots it passes: 1500 stays seen.
    w.accept(2100);
    CHECK(w.check(1500) == V::Duplicate);
    CHECK(w.check(1501) == V::Fresh);
    // A jump of more than the window forgets everything before it.
    w.accept(100000);
    CHECK(w.check(99999) == V::Fresh);
    CHECK(w.check(2100) == V::TooOld);
}

TEST_CASE("net auth limiter: three wrong PINs in 10 s lock that address out for 30 s") {
    AuthLimiter limit;
    const uint64_t t0 = 50'000'000;
    CHECK(limit.refusedFor("10.0.0.7", t0) == 0);
    limit.failed("10.0.0.7", t0);
    limit.failed("10.0.0.7", t0 + 1'000'000);
    CHECK(limit.refusedFor("10.0.0.7", t0 + 1'000'001) == 0);  // two: still allowed
    limit.failed("10.0.0.7", t0 + 2'000'000);
    CHECK(limit.refusedFor("10.0.0.7", t0 + 2'000'000) == kAuthLockoutUs);
    CHECK(limit.refusedFor("10.0.0.7", t0 + 31'999'999) == 1);
    CHECK(limit.refusedFor("10.0.0.8", t0 + 2'000'000) == 0);   // another address is not
    CHECK(limit.refusedFor("10.0.0.7", t0 + 32'000'000) == 0);  // over
    // Failures spread wider than the window never lock.
    AuthLimiter slow;
    for (uint64_t i = 0; i < 10; ++i) {
        slow.failed("10.0.0.9", t0 + i * 5'100'000);
        CHECK(slow.refusedFor("10.0.0.9", t0 + i * 5'100'000) == 0);
    }
    // Bounded: the oldest addresses are forgotten.
    AuthLimiter many;
    for (size_t i = 0; i < kAuthMaxAddresses + 10; ++i) many.failed(std::to_string(i), t0);
    CHECK(many.addresses() == kAuthMaxAddresses);
    CHECK(ipOf("127.0.0.1:47300") == "127.0.0.1");
}

TEST_CASE("net secure link: the right PIN establishes sealed links both ways") {
    LinkPair p({"4821", ""}, {"4821", "friday"});
    CHECK(p.client.state() == SecureLink::State::Handshake);
    CHECK(p.host.state() == SecureLink::State::Handshake);
    // Nothing plain leaves a PIN link before its handshake.
    CHECK_FALSE(p.client.seal(Channel::Control, bytes("Hello")));
    CHECK_FALSE(p.host.seal(Channel::Control, bytes("Welcome")));
    p.handshake();
    CHECK(p.wire.size() == 4);  // AuthStart, AuthReply, AuthFinish, AuthConfirm
    CHECK(p.client_failure.empty());
    CHECK(p.host_failure.empty());
    REQUIRE(p.client.state() == SecureLink::State::Established);
    REQUIRE(p.host.state() == SecureLink::State::Established);
    const auto hello = p.client.seal(Channel::Control, bytes("Hello"));
    REQUIRE(hello);
    LinkStep s = p.host.receive(Channel::Control, *hello);
    CHECK(s.deliver);
    CHECK(s.plaintext == bytes("Hello"));
    const auto welcome = p.host.seal(Channel::Control, bytes("Welcome"));
    s = p.client.receive(Channel::Control, *welcome);
    CHECK(s.plaintext == bytes("Welcome"));
    // A plain packet on an established link is not trusted.
    s = p.host.receive(Channel::Control, bytes("plain Hello"));
    CHECK_FALSE(s.deliver);
    CHECK(s.drop == DropReason::Forged);
}

TEST_CASE("net secure link: a wrong PIN is refused with the reason on both sides") {
    LinkPair p({"1111", ""}, {"4821", "friday"});
    p.handshake();
    CHECK(p.host.state() == SecureLink::State::Failed);
    CHECK(p.client.state() == SecureLink::State::Failed);
    CHECK(p.host_failure.find("wrong PIN") != std::string::npos);
    CHECK(p.host_guess);  // counts against the address
    CHECK(p.client_failure == "the host refused: wrong PIN");
    CHECK_FALSE(p.client.seal(Channel::Control, bytes("Hello")));
}

TEST_CASE("net secure link: PIN against no PIN, either way, and another session") {
    SUBCASE("a peer without a PIN at a host with one") {
        LinkPair p({"", ""}, {"4821", "friday"});
        CHECK(p.client.state() == SecureLink::State::Open);
        LinkStep s = p.host.receive(Channel::Control, helloBytes());
        CHECK_FALSE(s.deliver);  // its Hello is never applied
        CHECK(s.failure.find("the peer has no PIN") != std::string::npos);
        CHECK_FALSE(s.wrong_guess);
        // The peer (open) reads the host's Refuse as any refusal.
        const Decoded d = decode(s.reply, Direction::HostToPeer, Channel::Control);
        REQUIRE(d.ok);
        const auto& r = std::get<Refuse>(d.message);
        CHECK(r.reason == RefuseReason::AuthFailed);
        CHECK(r.text == "this session needs a PIN: join with --pin");
        CHECK(p.client.receive(Channel::Control, s.reply).deliver);
    }
    SUBCASE("a peer with a PIN at an open host") {
        LinkPair p({"4821", ""}, {"", "friday"});
        p.handshake();
        CHECK(p.host_failure.find("this session is open") != std::string::npos);
        CHECK(p.client_failure == "the host refused: this session has no PIN: join without --pin");
    }
    SUBCASE("another session's host") {
        LinkPair p({"4821", "friday"}, {"4821", "saturday"});
        p.handshake();
        CHECK(p.client_failure.find("the host's session is 'saturday'") != std::string::npos);
        CHECK(p.client.state() == SecureLink::State::Failed);
    }
    SUBCASE("open both: messages pass as they are") {
        LinkPair p({"", ""}, {"", ""});
        CHECK(p.client.start().empty());
        const auto hello = helloBytes();
        LinkStep s = p.host.receive(Channel::Control, hello);
        CHECK(s.deliver);
        CHECK(s.plaintext == hello);
        CHECK(*p.host.seal(Channel::Control, hello) == hello);
    }
}

TEST_CASE("net secure link: PIN rules for the command line") {
    CHECK(pinProblem("4821").empty());
    CHECK(pinProblem("000000000000").empty());
    CHECK(pinProblem("482") == "expected 4 to 12 digits, got 3 characters");
    CHECK(pinProblem("") == "expected 4 to 12 digits, got 0 characters");
    CHECK(pinProblem("1234567890123") == "expected 4 to 12 digits, got 13 characters");
    CHECK(pinProblem("12a4") == "only digits 0-9, character 3 is not one");
    CHECK(pinProblem("12 4").find("character 3") != std::string::npos);
}

namespace {

// What a listener recorded: the four handshake messages and sealed traffic after them.
struct Transcript {
    AuthStart start;
    AuthReply reply;
    AuthFinish finish;
    AuthConfirm confirm;
    std::vector<uint8_t> first_sealed;  // the client's first sealed control packet (Hello)
};

template <class T>
T decoded(const std::vector<uint8_t>& b, Direction dir) {
    const Decoded d = decode(b, dir, Channel::Control);
    REQUIRE_MESSAGE(d.ok, d.error);
    return std::get<T>(d.message);
}

// Every check an offline attacker can make for one candidate PIN with only the transcript:
// the candidate's generator, that both shares are valid elements of the group it generates
// (ristretto255 has prime order: every element other than the identity is a multiple of
// every generator, so this holds for every candidate), and "keys" from everything public
// (the generator, the shares, their combinations) tried on both tags and on the sealed
// packet. True: the transcript singles this PIN out.
bool attackerAccepts(const Transcript& t, const std::string& pin, bool& consistent) {
    CpaceContext c;
    c.pin = pin;
    c.session = t.reply.session;
    c.client_nonce = t.start.client_nonce;
    c.host_nonce = t.reply.host_nonce;
    const CpacePoint g = cpaceGenerator(c);
    consistent = crypto_core_ristretto255_is_valid_point(g.data()) == 1 &&
                 crypto_core_ristretto255_is_valid_point(t.reply.host_share.data()) == 1 &&
                 crypto_core_ristretto255_is_valid_point(t.finish.client_share.data()) == 1 &&
                 g != t.reply.host_share && g != t.finish.client_share;
    // Candidate "shared secrets" computable without a scalar: a key derived from them
    // would have to be what the real keys are for the attack to work.
    std::vector<CpacePoint> guesses = {g, t.reply.host_share, t.finish.client_share};
    CpacePoint sum{}, diff{};
    crypto_core_ristretto255_add(sum.data(), t.reply.host_share.data(),
                                 t.finish.client_share.data());
    crypto_core_ristretto255_sub(diff.data(), t.reply.host_share.data(), g.data());
    guesses.push_back(sum);
    guesses.push_back(diff);
    CpaceScalar one{};
    one[0] = 1;  // as if a side had used y = 1
    for (const CpacePoint& k : guesses) {
        auto keys = cpaceKeys(one, k, c, t.finish.client_share, t.reply.host_share);
        if (!keys) continue;
        const AuthTag tag =
            confirmTag(keys->client_confirm, true, t.finish.client_share, t.reply.host_share);
        if (tagsEqual(tag, t.finish.client_confirm)) return true;
        const AuthTag host_tag =
            confirmTag(keys->host_confirm, false, t.finish.client_share, t.reply.host_share);
        if (tagsEqual(host_tag, t.confirm.host_confirm)) return true;
        PacketOpener opener(keys->client_to_host, SealDirection::ClientToHost);
        if (opener.open(Channel::Control, t.first_sealed).reason == DropReason::None) return true;
    }
    return false;
}

}  // namespace

TEST_CASE("net cpace: a recorded handshake does not single out its PIN among all 10 000") {
    const std::string real = "4821";
    LinkPair p({real, ""}, {real, "friday"});
    p.handshake();
    REQUIRE(p.client.state() == SecureLink::State::Established);
    REQUIRE(p.wire.size() == 4);
    Transcript t;
    t.start = decoded<AuthStart>(p.wire[0], Direction::PeerToHost);
    t.reply = decoded<AuthReply>(p.wire[1], Direction::HostToPeer);
    t.finish = decoded<AuthFinish>(p.wire[2], Direction::PeerToHost);
    t.confirm = decoded<AuthConfirm>(p.wire[3], Direction::HostToPeer);
    t.first_sealed = *p.client.seal(Channel::Control, helloBytes());
    // Nothing on the wire contains the PIN or a hash of it alone.
    for (const auto& packet : p.wire)
        CHECK(std::search(packet.begin(), packet.end(), real.begin(), real.end()) == packet.end());

    size_t consistent_pins = 0, accepted_pins = 0;
    for (int i = 0; i < 10000; ++i) {
        char pin[8];
        std::snprintf(pin, sizeof pin, "%04d", i);
        bool consistent = false;
        if (attackerAccepts(t, pin, consistent)) ++accepted_pins;
        consistent_pins += consistent ? 1 : 0;
    }
    // Every PIN explains the transcript; none is told apart, the real one included.
    CHECK(consistent_pins == 10000);
    CHECK(accepted_pins == 0);

    // The attacker is not toothless: against a challenge-response keyed by a hash of the PIN
    // (what the handshake must not be), the same search finds exactly the real PIN.
    std::array<uint8_t, 32> challenge_tag{};
    crypto_generichash(challenge_tag.data(), 32, t.start.client_nonce.data(), 16,
                       reinterpret_cast<const uint8_t*>(real.data()), real.size());
    size_t weak_hits = 0;
    std::string found;
    for (int i = 0; i < 10000; ++i) {
        char pin[8];
        std::snprintf(pin, sizeof pin, "%04d", i);
        std::array<uint8_t, 32> tag{};
        crypto_generichash(tag.data(), 32, t.start.client_nonce.data(), 16,
                           reinterpret_cast<const uint8_t*>(pin), 4);
        if (tag == challenge_tag) {
            ++weak_hits;
            found = pin;
        }
    }
    CHECK(weak_hits == 1);
    CHECK(found == real);
}
