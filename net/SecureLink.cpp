// One connection's handshake and sealing (see SecureLink.h, PROTOCOL.md "Session security").
#include "net/SecureLink.h"

namespace lantern::net {
namespace {

enum class Step : uint8_t { WaitStart, WaitReply, WaitFinish, WaitConfirm, Done };

std::string typeName(MessageType type) {
    const ReceiveRule* rule = receiveRule(uint8_t(type));
    return rule ? rule->name : "an unknown message";
}

}  // namespace

struct SecureLink::Impl {
    SecurityConfig config;
    bool is_host = false;
    State state = State::Open;
    Step step = Step::Done;
    CpaceContext context;
    CpaceShare mine;
    CpacePoint host_share{};  // client: the host's share, for its confirmation tag
    SessionKeys keys;
    PacketSealer sealer;
    PacketOpener opener;

    ~Impl() {
        wipe(mine.secret);
        wipe(keys);
        std::fill(context.pin.begin(), context.pin.end(), '\0');
        std::fill(config.pin.begin(), config.pin.end(), '\0');
    }

    LinkStep fail(std::string why, std::string refuse_text, bool guess) {
        LinkStep s;
        state = State::Failed;
        wipe(mine.secret);
        wipe(keys);
        s.failure = std::move(why);
        if (is_host && !refuse_text.empty()) s.reply = refusal(refuse_text);
        s.wrong_guess = guess;
        return s;
    }

    void establish(SealDirection send_dir, const SessionKey& send, SealDirection recv_dir,
                   const SessionKey& recv) {
        sealer = PacketSealer(send, send_dir);
        opener = PacketOpener(recv, recv_dir);
        wipe(keys);
        state = State::Established;
        step = Step::Done;
    }

    LinkStep open(Channel channel, std::span<const uint8_t> bytes);
    LinkStep hostHandshake(const Decoded& d);
    LinkStep clientHandshake(const Decoded& d);
};

LinkStep SecureLink::Impl::open(Channel channel, std::span<const uint8_t> bytes) {
    LinkStep s;
    // An open host tells a peer that brought a PIN why it cannot join.
    if (is_host && bytes.size() >= kHeaderBytes && bytes[6] == uint8_t(MessageType::AuthStart)) {
        const Decoded d = decode(bytes, Direction::PeerToHost, channel);
        if (d.ok)
            return fail("the peer has a PIN (--pin) but this session is open (no PIN)",
                        "this session has no PIN: join without --pin", false);
    }
    s.deliver = true;
    s.plaintext.assign(bytes.begin(), bytes.end());
    return s;
}

LinkStep SecureLink::Impl::hostHandshake(const Decoded& d) {
    LinkStep s;
    if (step == Step::WaitStart) {
        if (const auto* start = std::get_if<AuthStart>(&d.message); d.ok && start) {
            context.client_nonce = start->client_nonce;
            randomBytes(context.host_nonce.data(), context.host_nonce.size());
            mine = cpaceShare(cpaceGenerator(context));
            s.reply = encode(AuthReply{context.host_nonce, context.session, mine.share});
            step = Step::WaitFinish;
            return s;
        }
        if (!d.ok && d.reason == DropReason::BadVersion)
            return fail("the peer speaks protocol " + std::to_string(d.peer_version) +
                            ", this host speaks " + std::to_string(kProtocolVersion),
                        "peer speaks " + std::to_string(d.peer_version) + ", host speaks " +
                            std::to_string(kProtocolVersion),
                        false);
        if (d.ok)
            return fail("the peer has no PIN (it sent " + typeName(d.type) +
                            " without the PIN handshake) but this session needs one",
                        "this session needs a PIN: join with --pin", false);
        s.drop = DropReason::Unauthenticated;
        return s;
    }
    if (const auto* finish = std::get_if<AuthFinish>(&d.message); d.ok && finish) {
        auto keys_or =
            cpaceKeys(mine.secret, finish->client_share, context, finish->client_share, mine.share);
        wipe(mine.secret);
        if (!keys_or)
            return fail("broken PIN handshake: the peer's share is not a valid group element",
                        "PIN handshake failed: invalid share", true);
        keys = *keys_or;
        wipe(*keys_or);
        const AuthTag expected =
            confirmTag(keys.client_confirm, true, finish->client_share, mine.share);
        if (!tagsEqual(expected, finish->client_confirm))
            return fail("wrong PIN (the peer's key confirmation did not verify)", "wrong PIN",
                        true);
        s.reply = encode(
            AuthConfirm{confirmTag(keys.host_confirm, false, finish->client_share, mine.share)});
        establish(SealDirection::HostToClient, keys.host_to_client, SealDirection::ClientToHost,
                  keys.client_to_host);
        s.established = true;
        return s;
    }
    if (d.ok)
        return fail("broken PIN handshake: " + typeName(d.type) + " instead of AuthFinish",
                    "PIN handshake failed: out of order", true);
    s.drop = DropReason::Unauthenticated;
    return s;
}

LinkStep SecureLink::Impl::clientHandshake(const Decoded& d) {
    LinkStep s;
    if (const auto* refuse = std::get_if<Refuse>(&d.message); d.ok && refuse)
        return fail("the host refused: " + refuse->text, "", false);
    if (const auto* reply = std::get_if<AuthReply>(&d.message);
        d.ok && reply && step == Step::WaitReply) {
        if (!config.session.empty() && reply->session != config.session)
            return fail("the host's session is '" + reply->session + "', this peer's is '" +
                            config.session + "'",
                        "", false);
        context.session = reply->session;
        context.host_nonce = reply->host_nonce;
        mine = cpaceShare(cpaceGenerator(context));
        auto keys_or =
            cpaceKeys(mine.secret, reply->host_share, context, mine.share, reply->host_share);
        wipe(mine.secret);
        if (!keys_or) return fail("the host's share is not a valid group element", "", false);
        keys = *keys_or;
        wipe(*keys_or);
        s.reply = encode(AuthFinish{
            mine.share, confirmTag(keys.client_confirm, true, mine.share, reply->host_share)});
        host_share = reply->host_share;
        step = Step::WaitConfirm;
        return s;
    }
    if (const auto* confirm = std::get_if<AuthConfirm>(&d.message);
        d.ok && confirm && step == Step::WaitConfirm) {
        const AuthTag expected = confirmTag(keys.host_confirm, false, mine.share, host_share);
        if (!tagsEqual(expected, confirm->host_confirm))
            return fail("the host's key confirmation did not verify (a wrong PIN, or not the host)",
                        "", false);
        establish(SealDirection::ClientToHost, keys.client_to_host, SealDirection::HostToClient,
                  keys.host_to_client);
        s.established = true;
        return s;
    }
    s.drop = DropReason::Unauthenticated;
    return s;
}

SecureLink::SecureLink(std::unique_ptr<Impl> impl) : m(std::move(impl)) {}
SecureLink::SecureLink(SecureLink&&) noexcept = default;
SecureLink& SecureLink::operator=(SecureLink&&) noexcept = default;
SecureLink::~SecureLink() = default;

SecureLink SecureLink::host(const SecurityConfig& config) {
    auto impl = std::make_unique<Impl>();
    impl->config = config;
    impl->is_host = true;
    if (!config.pin.empty()) {
        cryptoReady();
        impl->state = State::Handshake;
        impl->step = Step::WaitStart;
        impl->context.pin = config.pin;
        impl->context.session = config.session;
    }
    return SecureLink(std::move(impl));
}

SecureLink SecureLink::client(const SecurityConfig& config) {
    auto impl = std::make_unique<Impl>();
    impl->config = config;
    if (!config.pin.empty()) {
        cryptoReady();
        impl->state = State::Handshake;
        impl->step = Step::WaitReply;
        impl->context.pin = config.pin;
        randomBytes(impl->context.client_nonce.data(), impl->context.client_nonce.size());
    }
    return SecureLink(std::move(impl));
}

std::vector<uint8_t> SecureLink::start() {
    if (m->is_host || m->state != State::Handshake) return {};
    return encode(AuthStart{m->context.client_nonce});
}

LinkStep SecureLink::receive(Channel channel, std::span<const uint8_t> bytes) {
    switch (m->state) {
        case State::Open:
            return m->open(channel, bytes);
        case State::Established: {
            LinkStep s;
            Opened o = m->opener.open(channel, bytes);
            if (o.reason != DropReason::None) {
                s.drop = o.reason;
                return s;
            }
            s.deliver = true;
            s.plaintext = std::move(o.plaintext);
            return s;
        }
        case State::Handshake: {
            const Decoded d =
                decode(bytes, m->is_host ? Direction::PeerToHost : Direction::HostToPeer, channel);
            return m->is_host ? m->hostHandshake(d) : m->clientHandshake(d);
        }
        case State::Failed:
            break;
    }
    LinkStep s;
    s.drop = DropReason::Unauthenticated;
    return s;
}

std::optional<std::vector<uint8_t>> SecureLink::seal(Channel channel,
                                                     std::span<const uint8_t> plaintext) {
    if (m->state == State::Open) return std::vector<uint8_t>(plaintext.begin(), plaintext.end());
    if (m->state == State::Established) return m->sealer.seal(channel, plaintext);
    return std::nullopt;
}

SecureLink::State SecureLink::state() const {
    return m->state;
}

bool SecureLink::secured() const {
    return !m->config.pin.empty();
}

std::vector<uint8_t> SecureLink::refusal(const std::string& text) {
    return encode(
        Refuse{RefuseReason::AuthFailed, kProtocolVersion, text.substr(0, kMaxRefuseTextBytes)});
}

std::string pinProblem(const std::string& pin) {
    if (pin.size() < kMinPinDigits || pin.size() > kMaxPinDigits)
        return "expected " + std::to_string(kMinPinDigits) + " to " +
               std::to_string(kMaxPinDigits) + " digits, got " + std::to_string(pin.size()) +
               " characters";
    for (size_t i = 0; i < pin.size(); ++i) {
        if (pin[i] < '0' || pin[i] > '9')
            return "only digits 0-9, character " + std::to_string(i + 1) + " is not one";
    }
    return {};
}

const char* linkStateName(SecureLink::State state) {
    switch (state) {
        case SecureLink::State::Open:
            return "open";
        case SecureLink::State::Handshake:
            return "handshake";
        case SecureLink::State::Established:
            return "established";
        case SecureLink::State::Failed:
            return "failed";
    }
    return "invalid";
}

}  // namespace lantern::net
