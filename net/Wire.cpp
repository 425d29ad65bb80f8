// Wire.cpp: the receive table, framing, and the Writer/Reader pieces that are not
// one-liners. See Wire.h for the contract.
#include "net/Wire.h"

#include <algorithm>
#include <type_traits>

#include "net/Utf8.h"

namespace lantern::net {
namespace {

constexpr size_t kTextPrefix = 1;
constexpr size_t kBlobPrefix = 2;
constexpr size_t kSampleBytes = 13;
constexpr size_t kRosterEntryMax = 4 + kTextPrefix + kMaxNameBytes + 4 + 1 + 8 + 1;
constexpr size_t kHandoverEntryMax = 8 + 1 + kTextPrefix + kMaxNameBytes + 4 + 16;

// Hard maximum of every message, header included. A test fills every field to its bound
// and checks the encoding fits, so these cannot drift from the serialize functions.
constexpr std::array<ReceiveRule, kMessageTypeCount> kRules = {{
    {MessageType::None, "None", Direction::Either, Channel::Control, 0},
    {MessageType::Hello, "Hello", Direction::PeerToHost, Channel::Control,
     kHeaderBytes + 2 + kTextPrefix + kMaxNameBytes + 4 + 4 + 1 + 16 + 8 + 4 + 1},
    {MessageType::Welcome, "Welcome", Direction::HostToPeer, Channel::Control,
     kHeaderBytes + 4 + 16 + 2 + 1 + 4 + 1 + (kMaxLocalPlayers - 1) * (4 + 1)},
    {MessageType::Refuse, "Refuse", Direction::HostToPeer, Channel::Control,
     kHeaderBytes + 1 + 2 + kTextPrefix + kMaxRefuseTextBytes},
    {MessageType::Resize, "Resize", Direction::PeerToHost, Channel::Control, kHeaderBytes + 8},
    {MessageType::Input, "Input", Direction::PeerToHost, Channel::Input,
     kHeaderBytes + 1 + 4 + 8 + 1 + kMaxInputsPerMessage* kSampleBytes},
    {MessageType::FrameSlice, "FrameSlice", Direction::HostToPeer, Channel::Frames,
     kMaxSliceMessageBytes},
    {MessageType::JpegTables, "JpegTables", Direction::HostToPeer, Channel::Control,
     kHeaderBytes + 1 + kBlobPrefix + kMaxJpegTablesBytes},
    {MessageType::Ping, "Ping", Direction::Either, Channel::Telemetry, kHeaderBytes + 12},
    {MessageType::Pong, "Pong", Direction::Either, Channel::Telemetry, kHeaderBytes + 28},
    {MessageType::TelemetrySummary, "TelemetrySummary", Direction::PeerToHost, Channel::Telemetry,
     kHeaderBytes + 14 * 4},
    {MessageType::Roster, "Roster", Direction::HostToPeer, Channel::Control,
     kHeaderBytes + 4 + 8 + 1 + kMaxPlayers* kRosterEntryMax},
    {MessageType::Bye, "Bye", Direction::Either, Channel::Control, kHeaderBytes + 1},
    {MessageType::SnapshotChunk, "SnapshotChunk", Direction::HostToPeer, Channel::Control,
     kHeaderBytes + 4 + 4 + 1 + 1 + kBlobPrefix + kSnapshotChunkBytes},
    {MessageType::SeatTokens, "SeatTokens", Direction::HostToPeer, Channel::Control,
     kHeaderBytes + 1 + 1 + kMaxPlayers*(4 + 16)},
    {MessageType::Handover, "Handover", Direction::PeerToHost, Channel::Control,
     kHeaderBytes + 1 + kMaxPlayers* kHandoverEntryMax},
    {MessageType::Padding, "Padding", Direction::HostToPeer, Channel::Frames,
     kHeaderBytes + kBlobPrefix + kMaxPaddingFillerBytes},
    {MessageType::AuthStart, "AuthStart", Direction::PeerToHost, Channel::Control,
     kHeaderBytes + 16},
    {MessageType::AuthReply, "AuthReply", Direction::HostToPeer, Channel::Control,
     kHeaderBytes + 16 + kTextPrefix + kMaxNameBytes + 32},
    {MessageType::AuthFinish, "AuthFinish", Direction::PeerToHost, Channel::Control,
     kHeaderBytes + 32 + 32},
    {MessageType::AuthConfirm, "AuthConfirm", Direction::HostToPeer, Channel::Control,
     kHeaderBytes + 32},
}};
static_assert(kMaxSliceMessageBytes + kEnetOverheadBytes + kAeadOverheadBytes <= kDatagramBytes);

uint64_t readLe(std::span<const uint8_t> b, size_t at, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= uint64_t(b[at + i]) << (8 * i);
    return v;
}

Decoded failed(Decoded d, DropReason reason, std::string error) {
    d.ok = false;
    d.reason = reason;
    d.error = std::move(error);
    return d;
}

// Parses the payload into the variant alternative of `type`.
template <class T>
bool readPayload(Reader& r, Message& out) {
    T m{};
    serialize(r, m);
    if (!r.ok()) return false;
    out = std::move(m);
    return true;
}

bool readByType(MessageType type, Reader& r, Message& out) {
    switch (type) {
        case MessageType::Hello:
            return readPayload<Hello>(r, out);
        case MessageType::Welcome:
            return readPayload<Welcome>(r, out);
        case MessageType::Refuse:
            return readPayload<Refuse>(r, out);
        case MessageType::Resize:
            return readPayload<Resize>(r, out);
        case MessageType::Input:
            return readPayload<Input>(r, out);
        case MessageType::FrameSlice:
            return readPayload<FrameSlice>(r, out);
        case MessageType::JpegTables:
            return readPayload<JpegTables>(r, out);
        case MessageType::Ping:
            return readPayload<Ping>(r, out);
        case MessageType::Pong:
            return readPayload<Pong>(r, out);
        case MessageType::TelemetrySummary:
            return readPayload<TelemetrySummary>(r, out);
        case MessageType::Roster:
            return readPayload<Roster>(r, out);
        case MessageType::Bye:
            return readPayload<Bye>(r, out);
        case MessageType::SnapshotChunk:
            return readPayload<SnapshotChunk>(r, out);
        case MessageType::SeatTokens:
            return readPayload<SeatTokens>(r, out);
        case MessageType::Handover:
            return readPayload<Handover>(r, out);
        case MessageType::Padding:
            return readPayload<Padding>(r, out);
        case MessageType::AuthStart:
            return readPayload<AuthStart>(r, out);
        case MessageType::AuthReply:
            return readPayload<AuthReply>(r, out);
        case MessageType::AuthFinish:
            return readPayload<AuthFinish>(r, out);
        case MessageType::AuthConfirm:
            return readPayload<AuthConfirm>(r, out);
        case MessageType::None:
            break;
    }
    return false;
}

// Header checks in the order of PROTOCOL.md "Receiving": each failure names its cause.
Decoded checkHeader(std::span<const uint8_t> bytes, Direction expected,
                    std::optional<Channel> channel, const ReceiveRule*& rule) {
    Decoded d;
    if (bytes.size() < kHeaderBytes)
        return failed(d, DropReason::Truncated,
                      "header: " + std::to_string(bytes.size()) + " bytes, need 10");
    if (readLe(bytes, 0, 4) != kMagic) return failed(d, DropReason::BadMagic, "header: bad magic");
    d.peer_version = uint16_t(readLe(bytes, 4, 2));
    uint8_t type = bytes[6];
    rule = receiveRule(type);
    if (rule) d.type = rule->type;
    // Refuse's layout is frozen so a refused peer of any version learns why.
    if (d.peer_version != kProtocolVersion && d.type != MessageType::Refuse)
        return failed(d, DropReason::BadVersion,
                      "header: protocol version " + std::to_string(d.peer_version) +
                          " received, this build speaks " + std::to_string(kProtocolVersion));
    if (!rule)
        return failed(d, DropReason::UnknownType, "header: unknown type " + std::to_string(type));
    std::string name = rule->name;
    if (bytes[7] != 0) return failed(d, DropReason::BadFlags, name + ": reserved flags set");
    if ((uint8_t(rule->direction) & uint8_t(expected)) == 0)
        return failed(d, DropReason::WrongDirection, name + ": not allowed in this direction");
    if (channel && *channel != rule->channel)
        return failed(d, DropReason::WrongChannel,
                      name + ": on channel " + std::to_string(int(*channel)) + ", belongs on " +
                          std::to_string(int(rule->channel)));
    // The declared size is bounded before anything else is believed about the payload.
    size_t length = readLe(bytes, 8, 2);
    size_t actual = bytes.size() - kHeaderBytes;
    if (kHeaderBytes + length > rule->max_bytes)
        return failed(d, DropReason::TooLarge,
                      name + ": " + std::to_string(kHeaderBytes + length) + " bytes, max " +
                          std::to_string(rule->max_bytes));
    if (length > actual)
        return failed(d, DropReason::Truncated,
                      name + ": payload length " + std::to_string(length) + ", only " +
                          std::to_string(actual) + " bytes");
    if (length < actual)
        return failed(d, DropReason::TrailingBytes,
                      name + ": " + std::to_string(actual - length) + " bytes after the payload");
    d.ok = true;
    return d;
}

}  // namespace

const char* dropReasonName(DropReason reason) {
    static constexpr std::array<const char*, kDropReasonCount> kNames = {
        "none",         "truncated", "trailing_bytes",  "bad_magic",     "bad_version",
        "unknown_type", "bad_flags", "wrong_direction", "wrong_channel", "too_large",
        "bad_length",   "bad_field", "forged",          "replayed",      "unauthenticated"};
    size_t i = size_t(reason);
    return i < kNames.size() ? kNames[i] : "invalid";
}

bool DropCounters::record(DropReason reason, uint64_t now_us) {
    by_reason[std::min(size_t(reason), kDropReasonCount - 1)]++;
    // A flood of junk must not become a flood of log lines (DESIGN §9).
    if (logged_once && now_us - last_log_us < 1'000'000) return false;
    logged_once = true;
    last_log_us = now_us;
    return true;
}

uint64_t DropCounters::total() const {
    uint64_t sum = 0;
    for (size_t i = 1; i < kDropReasonCount; ++i) sum += by_reason[i];
    return sum;
}

void Writer::text(std::string& s, size_t max, const char* field) {
    check(s.size() <= max, field, "longer than its bound");
    if (m_ok) {
        if (const auto bad = checkText(s)) fail(field, describe(*bad));
    }
    if (!m_ok) return;
    m_bytes.push_back(uint8_t(s.size()));
    m_bytes.insert(m_bytes.end(), s.begin(), s.end());
}

void Writer::blob(std::vector<uint8_t>& b, size_t max, const char* field) {
    check(b.size() <= max, field, "longer than its bound");
    if (!m_ok) return;
    put(b.size(), 2);
    m_bytes.insert(m_bytes.end(), b.begin(), b.end());
}

void Writer::fail(const char* field, std::string reason) {
    if (!m_ok) return;
    m_ok = false;
    m_error = std::string(field) + ": " + reason;
}

void Reader::fail(const char* field, std::string reason, DropReason why) {
    if (!m_ok) return;  // sticky: the first cause is the one worth reporting
    m_ok = false;
    m_reason = why;
    m_error = std::string(field) + ": " + reason;
}

bool Reader::need(size_t n, const char* field) {
    if (!m_ok) return false;
    if (remaining() >= n) return true;
    fail(field, "needs " + std::to_string(n) + " bytes, " + std::to_string(remaining()) + " left",
         DropReason::BadLength);
    return false;
}

uint64_t Reader::get(int n, const char* field) {
    if (!need(size_t(n), field)) return 0;
    uint64_t v = readLe(m_bytes, m_pos, n);
    m_pos += size_t(n);
    return v;
}

void Reader::boolean(bool& v, const char* field) {
    uint8_t b = uint8_t(get(1, field));
    check(b <= 1, field, "not 0 or 1");
    v = b == 1;
}

void Reader::text(std::string& s, size_t max, const char* field) {
    size_t n = size_t(get(1, field));
    s.clear();
    if (!m_ok) return;
    if (n > max)
        return fail(field, "length " + std::to_string(n) + " above max " + std::to_string(max),
                    DropReason::BadLength);
    if (!need(n, field)) return;
    const std::string_view text(reinterpret_cast<const char*>(m_bytes.data() + m_pos), n);
    // Whole characters only, and no control characters: names end up in logs, telemetry
    // and on terminals (a split character makes a telemetry line unreadable).
    if (const auto bad = checkText(text)) return fail(field, describe(*bad));
    s.assign(text);
    m_pos += n;
}

void Reader::blob(std::vector<uint8_t>& b, size_t max, const char* field) {
    size_t n = size_t(get(2, field));
    b.clear();
    if (!m_ok) return;
    if (n > max)
        return fail(field, "length " + std::to_string(n) + " above max " + std::to_string(max),
                    DropReason::BadLength);
    if (!need(n, field)) return;
    auto first = m_bytes.begin() + std::ptrdiff_t(m_pos);
    b.assign(first, first + std::ptrdiff_t(n));
    m_pos += n;
}

const ReceiveRule* receiveRule(uint8_t type) {
    if (type == 0 || type >= kMessageTypeCount) return nullptr;
    return &kRules[type];
}

MessageType messageType(const Message& m) {
    return MessageType(m.index() + 1);
}

bool allowedBeforeWelcome(MessageType type, Direction received) {
    switch (type) {
        case MessageType::Ping:
        case MessageType::Pong:
        case MessageType::Bye:
            return true;
        case MessageType::Hello:
            return received == Direction::PeerToHost;
        case MessageType::Welcome:
        case MessageType::Refuse:
            return received == Direction::HostToPeer;
        default:
            return false;
    }
}

std::vector<uint8_t> encode(const Message& message) {
    const ReceiveRule* rule = receiveRule(uint8_t(messageType(message)));
    Writer w;
    uint32_t magic = kMagic;
    uint16_t version = kProtocolVersion, length = 0;
    uint8_t type = uint8_t(rule->type), flags = 0;
    w.u32(magic, "magic");
    w.u16(version, "version");
    w.u8(type, "type");
    w.u8(flags, "flags");
    w.u16(length, "length");
    // The Writer only reads its arguments; serialize takes non-const refs so that one
    // function serves both directions.
    std::visit([&](const auto& m) { serialize(w, const_cast<std::decay_t<decltype(m)>&>(m)); },
               message);
    auto& bytes = w.bytes();
    if (!w.ok() || bytes.size() > rule->max_bytes) return {};
    size_t payload = bytes.size() - kHeaderBytes;
    bytes[8] = uint8_t(payload);
    bytes[9] = uint8_t(payload >> 8);
    return std::move(bytes);
}

Decoded decode(std::span<const uint8_t> bytes, Direction expected, std::optional<Channel> channel) {
    const ReceiveRule* rule = nullptr;
    Decoded d = checkHeader(bytes, expected, channel, rule);
    if (!d.ok) return d;
    Reader r(bytes.subspan(kHeaderBytes));
    if (!readByType(rule->type, r, d.message))
        return failed(std::move(d), r.reason(), std::string(rule->name) + "." + r.error());
    if (!r.atEnd())
        return failed(std::move(d), DropReason::TrailingBytes,
                      std::string(rule->name) + ": " + std::to_string(r.remaining()) +
                          " payload bytes left unread");
    return d;
}

Decoded decode(std::span<const uint8_t> bytes, Direction expected, std::optional<Channel> channel,
               DropCounters& drops, uint64_t now_us) {
    Decoded d = decode(bytes, expected, channel);
    if (!d.ok) drops.record(d.reason, now_us);
    return d;
}

int16_t moveToWire(float v) {
    if (!std::isfinite(v)) return 0;
    return int16_t(std::lround(std::clamp(v, -1.0f, 1.0f) * float(kMoveScale)));
}

float moveFromWire(int16_t v) {
    return std::clamp(float(v) / float(kMoveScale), -1.0f, 1.0f);
}

}  // namespace lantern::net
