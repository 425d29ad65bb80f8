// Wire: the byte Writer/Reader pair, ONE serialize function per message used for both
// directions (so the writer and the reader cannot disagree on a field or a bound), and
// encode/decode of whole framed messages against the receive table (PROTOCOL.md).
// Contract: pure functions over caller-owned bytes; no clock (time is passed in), no
// globals, no exceptions for bad input: a Reader fails sticky on the first short read or
// broken bound and remembers which field and why. Any thread; nothing is shared.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "net/Messages.h"

namespace lantern::net {

// Why a received packet was dropped. Order is ABI of the counters only, not of the wire.
enum class DropReason : uint8_t {
    None = 0,
    Truncated,      // shorter than the header, or than the header's payload length
    TrailingBytes,  // longer than the header says, or payload bytes left unread
    BadMagic,
    BadVersion,
    UnknownType,
    BadFlags,        // reserved header flags set
    WrongDirection,  // e.g. a peer sending FrameSlice to the host
    WrongChannel,
    TooLarge,   // above the type's hard maximum
    BadLength,  // an inner length runs past the payload or above its bound
    BadField,   // a value out of its range (enum, rectangle, index, float ...)
    // Session security (net/SecureLink.h), counted by the net thread:
    Forged,           // a sealed packet whose tag does not verify (forged or modified)
    Replayed,         // a sealed packet whose counter was seen already or is too old
    Unauthenticated,  // a plain packet where only sealed ones (or the handshake) may come
};
inline constexpr size_t kDropReasonCount = 15;
const char* dropReasonName(DropReason reason);

// Rejected packets by reason. Owned by whoever receives (one per peer connection).
// record() says whether to log: at most once per second, with the time passed in.
struct DropCounters {
    std::array<uint64_t, kDropReasonCount> by_reason{};
    uint64_t last_log_us = 0;
    bool logged_once = false;

    bool record(DropReason reason, uint64_t now_us);
    uint64_t operator[](DropReason reason) const { return by_reason[size_t(reason)]; }
    uint64_t total() const;
};

// Writer: appends little-endian fields. Checks fail it too, so encode never emits a
// message the reader would reject.
class Writer {
public:
    static constexpr bool kReading = false;

    void u8(uint8_t& v, const char*) { m_bytes.push_back(v); }
    void u16(uint16_t& v, const char*) { put(v, 2); }
    void u32(uint32_t& v, const char*) { put(v, 4); }
    void u64(uint64_t& v, const char*) { put(v, 8); }
    void i16(int16_t& v, const char*) { put(uint16_t(v), 2); }
    void i32(int32_t& v, const char*) { put(uint32_t(v), 4); }
    void f32(float& v, const char*) { put(std::bit_cast<uint32_t>(v), 4); }
    void boolean(bool& v, const char*) { m_bytes.push_back(v ? 1 : 0); }
    template <size_t N>
    void raw(std::array<uint8_t, N>& v, const char*) {
        m_bytes.insert(m_bytes.end(), v.begin(), v.end());
    }
    void text(std::string& s, size_t max, const char* field);
    void blob(std::vector<uint8_t>& b, size_t max, const char* field);
    void check(bool cond, const char* field, const char* reason) {
        if (!cond) fail(field, reason);
    }
    void fail(const char* field, std::string reason);

    bool ok() const { return m_ok; }
    const std::string& error() const { return m_error; }
    std::vector<uint8_t>& bytes() { return m_bytes; }

private:
    void put(uint64_t v, int n) {
        for (int i = 0; i < n; ++i) m_bytes.push_back(uint8_t(v >> (8 * i)));
    }
    std::vector<uint8_t> m_bytes;
    bool m_ok = true;
    std::string m_error;
};

// Reader: consumes little-endian fields from a span it does not own (the span must
// outlive the reader). After the first failure every read yields zero and is ignored.
class Reader {
public:
    static constexpr bool kReading = true;

    explicit Reader(std::span<const uint8_t> bytes) : m_bytes(bytes) {}

    void u8(uint8_t& v, const char* f) { v = uint8_t(get(1, f)); }
    void u16(uint16_t& v, const char* f) { v = uint16_t(get(2, f)); }
    void u32(uint32_t& v, const char* f) { v = uint32_t(get(4, f)); }
    void u64(uint64_t& v, const char* f) { v = get(8, f); }
    void i16(int16_t& v, const char* f) { v = int16_t(uint16_t(get(2, f))); }
    void i32(int32_t& v, const char* f) { v = int32_t(uint32_t(get(4, f))); }
    void f32(float& v, const char* f) { v = std::bit_cast<float>(uint32_t(get(4, f))); }
    void boolean(bool& v, const char* f);
    template <size_t N>
    void raw(std::array<uint8_t, N>& v, const char* f) {
        if (!need(N, f)) return v.fill(0);
        std::memcpy(v.data(), m_bytes.data() + m_pos, N);
        m_pos += N;
    }
    void text(std::string& s, size_t max, const char* field);
    void blob(std::vector<uint8_t>& b, size_t max, const char* field);
    void check(bool cond, const char* field, const char* reason) {
        if (!cond) fail(field, reason);
    }
    void fail(const char* field, std::string reason, DropReason why = DropReason::BadField);

    bool ok() const { return m_ok; }
    bool atEnd() const { return m_pos == m_bytes.size(); }
    size_t remaining() const { return m_bytes.size() - m_pos; }
    const std::string& error() const { return m_error; }
    DropReason reason() const { return m_reason; }

private:
    bool need(size_t n, const char* field);
    uint64_t get(int n, const char* field);

    std::span<const uint8_t> m_bytes;
    size_t m_pos = 0;
    bool m_ok = true;
    std::string m_error;
    DropReason m_reason = DropReason::None;
};

// --- one serialize function per message: the field order below IS the wire layout ---

inline bool finiteIn(float v, float lo, float hi) {
    return std::isfinite(v) && v >= lo && v <= hi;
}

template <class Io>
void viewSize(Io& io, uint16_t& w, uint16_t& h) {
    io.u16(w, "view_width");
    io.check(w >= kMinViewSide && w <= kMaxViewSide, "view_width", "outside [16, 4096]");
    io.u16(h, "view_height");
    io.check(h >= kMinViewSide && h <= kMaxViewSide, "view_height", "outside [16, 4096]");
}

// A u8 count of at most `max` entries, then each entry: the one shape of every list.
template <class Io, class T>
void boundedList(Io& io, std::vector<T>& items, size_t min, size_t max, const char* field) {
    uint8_t count = uint8_t(std::min<size_t>(items.size(), 255));
    io.check(items.size() <= max, field, "too many entries");
    io.u8(count, field);
    io.check(count <= max, field, max == kMaxPlayers ? "more than 8" : "too many entries");
    io.check(count >= min, field, "empty");
    if (!io.ok()) return;
    if constexpr (Io::kReading) items.resize(count);
    for (size_t i = 0; io.ok() && i < count; ++i) serialize(io, items[i]);
}

template <class Io>
void serialize(Io& io, Hello& m) {
    io.u16(m.protocol_version, "protocol_version");
    io.check(m.protocol_version == kProtocolVersion, "protocol_version", "differs from header");
    io.text(m.name, kMaxNameBytes, "name");
    viewSize(io, m.view_width, m.view_height);
    io.f32(m.aspect, "aspect");
    io.check(finiteIn(m.aspect, kMinAspect, kMaxAspect), "aspect", "not finite in [0.2, 5]");
    io.boolean(m.has_rejoin_token, "has_rejoin_token");
    if (m.has_rejoin_token) io.raw(m.rejoin_token, "rejoin_token");
    io.u64(m.machine_id, "machine_id");
    io.check(m.machine_id != 0, "machine_id", "is 0 (no machine)");
    io.u32(m.host_score, "host_score");
    io.u8(m.local_players, "local_players");
    io.check(m.local_players >= 1 && m.local_players <= kMaxLocalPlayers, "local_players",
             "outside [1, 4]");
}

template <class Io>
void serialize(Io& io, WelcomeSeat& m) {
    io.u32(m.player_id, "player_id");
    io.check(m.player_id != 0, "player_id", "is 0 (no player)");
    io.u8(m.view, "view");
    io.check(m.view < kMaxPlayers, "view", "not below 8");
}

template <class Io>
void serialize(Io& io, Welcome& m) {
    io.u32(m.player_id, "player_id");
    io.check(m.player_id != 0, "player_id", "is 0 (no player)");
    io.raw(m.rejoin_token, "rejoin_token");
    io.u16(m.tick_rate_hz, "tick_rate_hz");
    io.check(m.tick_rate_hz >= 1 && m.tick_rate_hz <= kMaxTickRateHz, "tick_rate_hz",
             "outside [1, 1000]");
    io.u8(m.view, "view");
    io.check(m.view < kMaxPlayers, "view", "not below 8");
    viewSize(io, m.view_width, m.view_height);
    boundedList(io, m.more, 0, kMaxLocalPlayers - 1, "more");
}

template <class Io, class E>
void enumU8(Io& io, E& e, uint8_t lo, uint8_t hi, const char* field) {
    uint8_t v = uint8_t(e);
    io.u8(v, field);
    io.check(v >= lo && v <= hi, field, "unknown enum value");
    e = E(v);
}

// Layout frozen across protocol versions: a peer of any version can read why it was
// refused (PROTOCOL.md, "Handshake").
template <class Io>
void serialize(Io& io, Refuse& m) {
    enumU8(io, m.reason, 1, kRefuseReasonMax, "reason");
    io.u16(m.host_version, "host_version");
    io.text(m.text, kMaxRefuseTextBytes, "text");
}

template <class Io>
void serialize(Io& io, Resize& m) {
    viewSize(io, m.view_width, m.view_height);
    io.f32(m.aspect, "aspect");
    io.check(finiteIn(m.aspect, kMinAspect, kMaxAspect), "aspect", "not finite in [0.2, 5]");
}

template <class Io>
void serialize(Io& io, InputSample& s) {
    io.i16(s.move_x, "move_x");
    io.check(s.move_x >= -kMoveScale, "move_x", "is -32768 (outside [-32767, 32767])");
    io.i16(s.move_y, "move_y");
    io.check(s.move_y >= -kMoveScale, "move_y", "is -32768 (outside [-32767, 32767])");
    io.f32(s.look_x, "look_x");
    io.check(finiteIn(s.look_x, -kMaxLookDelta, kMaxLookDelta), "look_x", "not finite in ±6.3");
    io.f32(s.look_y, "look_y");
    io.check(finiteIn(s.look_y, -kMaxLookDelta, kMaxLookDelta), "look_y", "not finite in ±6.3");
    io.u8(s.buttons, "buttons");
    io.check((s.buttons & ~kButtonMask) == 0, "buttons", "reserved bits set");
}

template <class Io>
void serialize(Io& io, Input& m) {
    io.u8(m.local_index, "local_index");
    io.check(m.local_index < kMaxLocalPlayers, "local_index", "not below 4");
    io.u32(m.sequence, "sequence");
    io.u64(m.peer_time_us, "peer_time_us");
    io.u8(m.count, "count");
    io.check(m.count >= 1 && m.count <= kMaxInputsPerMessage, "count", "outside [1, 4]");
    // Sequences start at 1 (game/Input.h), so the oldest repeated one must be >= 1.
    io.check(m.sequence >= m.count, "sequence", "below count (sequences start at 1)");
    for (size_t i = 0; io.ok() && i < m.count; ++i) serialize(io, m.samples[i]);
}

// The tile must lie inside the view and on the MCU grid, so each slice decodes alone and
// the peer can blit it without clipping; only the last row/column may be short.
template <class Io>
void sliceRect(Io& io, FrameSlice& m) {
    io.u16(m.x, "x");
    io.u16(m.y, "y");
    io.u16(m.width, "width");
    io.u16(m.height, "height");
    io.check(m.width > 0 && m.height > 0, "rect", "empty");
    io.check(uint32_t(m.x) + m.width <= m.view_width, "rect", "beyond view width");
    io.check(uint32_t(m.y) + m.height <= m.view_height, "rect", "beyond view height");
    io.check(m.x % kMcuRows == 0 && m.y % kMcuRows == 0, "rect", "origin off the 16 px grid");
    io.check(m.width % kMcuRows == 0 || m.x + m.width == m.view_width, "rect",
             "width off the grid and not the last column");
    io.check(m.height % kMcuRows == 0 || m.y + m.height == m.view_height, "rect",
             "height off the grid and not the last row");
}

template <class Io>
void serialize(Io& io, FrameSlice& m) {
    io.u8(m.view, "view");
    io.check(m.view < kMaxPlayers, "view", "not below 8");
    io.u32(m.frame_id, "frame_id");
    io.u32(m.tick, "tick");
    io.u32(m.last_input_applied, "last_input_applied");
    io.u8(m.slice_index, "slice_index");
    io.u8(m.slice_count, "slice_count");
    io.check(m.slice_count >= 1, "slice_count", "is 0");
    io.check(m.slice_index < m.slice_count, "slice_index", "not below slice_count");
    viewSize(io, m.view_width, m.view_height);
    sliceRect(io, m);
    io.u8(m.quality, "quality");
    io.check(m.quality >= 1 && m.quality <= 100, "quality", "outside [1, 100]");
    io.u64(m.render_done_us, "render_done_us");
    io.u64(m.readback_done_us, "readback_done_us");
    io.u64(m.encode_done_us, "encode_done_us");
    io.u64(m.send_us, "send_us");
    io.check(m.render_done_us <= m.readback_done_us && m.readback_done_us <= m.encode_done_us &&
                 m.encode_done_us <= m.send_us,
             "stage timestamps", "not non-decreasing");
    io.blob(m.jpeg, kMaxSliceJpegBytes, "jpeg");
    io.check(!m.jpeg.empty(), "jpeg", "empty");
}

template <class Io>
void serialize(Io& io, JpegTables& m) {
    io.u8(m.quality, "quality");
    io.check(m.quality >= 1 && m.quality <= 100, "quality", "outside [1, 100]");
    io.blob(m.tables, kMaxJpegTablesBytes, "tables");
    const auto& t = m.tables;
    io.check(t.size() >= 4 && t[0] == 0xFF && t[1] == 0xD8 && t[t.size() - 2] == 0xFF &&
                 t[t.size() - 1] == 0xD9,
             "tables", "not an SOI..EOI tables-only stream");
}

template <class Io>
void serialize(Io& io, Ping& m) {
    io.u32(m.id, "id");
    io.u64(m.t0_us, "t0_us");
}

template <class Io>
void serialize(Io& io, Pong& m) {
    io.u32(m.id, "id");
    io.u64(m.t0_us, "t0_us");
    io.u64(m.t1_us, "t1_us");
    io.u64(m.t2_us, "t2_us");
    io.check(m.t2_us >= m.t1_us, "t2_us", "before t1_us");
}

template <class Io>
void percentiles(Io& io, uint32_t& p50, uint32_t& p95, const char* f50, const char* f95) {
    io.u32(p50, f50);
    io.u32(p95, f95);
    io.check(p50 <= p95, f95, "below p50");
}

template <class Io>
void serialize(Io& io, TelemetrySummary& m) {
    io.u32(m.window_us, "window_us");
    io.u32(m.frames_complete, "frames_complete");
    io.u32(m.frames_partial, "frames_partial");
    io.u32(m.frames_dropped, "frames_dropped");
    io.u32(m.slices_received, "slices_received");
    io.u32(m.slices_lost, "slices_lost");
    percentiles(io, m.decode_p50_us, m.decode_p95_us, "decode_p50_us", "decode_p95_us");
    percentiles(io, m.input_to_photon_p50_us, m.input_to_photon_p95_us, "input_to_photon_p50_us",
                "input_to_photon_p95_us");
    percentiles(io, m.frame_age_p50_us, m.frame_age_p95_us, "frame_age_p50_us", "frame_age_p95_us");
    percentiles(io, m.rtt_p50_us, m.rtt_p95_us, "rtt_p50_us", "rtt_p95_us");
}

template <class Io>
void serialize(Io& io, RosterEntry& e) {
    io.u32(e.player_id, "player_id");
    io.check(e.player_id != 0, "player_id", "is 0 (no player)");
    io.text(e.name, kMaxNameBytes, "name");
    io.i32(e.score, "score");
    enumU8(io, e.state, 0, kPlayerStateMax, "state");
    io.u64(e.machine_id, "machine_id");
    io.check(e.machine_id != 0, "machine_id", "is 0 (no machine)");
    io.u8(e.view, "view");
    io.check(e.view < kMaxPlayers, "view", "not below 8");
}

template <class Io>
void serialize(Io& io, Roster& m) {
    io.u32(m.tick, "tick");
    io.u64(m.host_machine_id, "host_machine_id");
    io.check(m.host_machine_id != 0, "host_machine_id", "is 0 (no machine)");
    boundedList(io, m.players, 0, kMaxPlayers, "players");
}

template <class Io>
void serialize(Io& io, SnapshotChunk& m) {
    io.u32(m.snapshot_id, "snapshot_id");
    io.u32(m.total_bytes, "total_bytes");
    io.check(m.total_bytes >= 1 && m.total_bytes <= kMaxSnapshotBytes, "total_bytes",
             "outside [1, 65536]");
    io.u8(m.chunk_index, "chunk_index");
    io.u8(m.chunk_count, "chunk_count");
    const size_t chunks = (size_t(m.total_bytes) + kSnapshotChunkBytes - 1) / kSnapshotChunkBytes;
    io.check(m.chunk_count == chunks, "chunk_count", "not ceil(total_bytes / 2048)");
    io.check(m.chunk_index < m.chunk_count, "chunk_index", "not below chunk_count");
    io.blob(m.data, kSnapshotChunkBytes, "data");
    // Every chunk but the last is full, the last holds the rest: offsets follow from the
    // index alone, so a receiver never has to trust a length against another.
    const size_t last = size_t(m.total_bytes) - (chunks - 1) * kSnapshotChunkBytes;
    const size_t want = m.chunk_index + 1u == m.chunk_count ? last : kSnapshotChunkBytes;
    io.check(m.data.size() == want, "data",
             "not the chunk's size (2048, or the rest for the last)");
}

template <class Io>
void serialize(Io& io, SeatToken& e) {
    io.u32(e.player_id, "player_id");
    io.check(e.player_id != 0, "player_id", "is 0 (no player)");
    io.raw(e.token, "token");
}

template <class Io>
void serialize(Io& io, SeatTokens& m) {
    io.boolean(m.standby, "standby");
    boundedList(io, m.seats, 0, kMaxPlayers, "seats");
    io.check(m.standby || m.seats.empty(), "seats", "set, not the standby");
}

template <class Io>
void serialize(Io& io, HandoverEntry& e) {
    io.u64(e.machine_id, "machine_id");
    io.check(e.machine_id != 0, "machine_id", "is 0 (no machine)");
    io.u8(e.local_index, "local_index");
    io.check(e.local_index < kMaxPlayers, "local_index", "not below 8");
    io.text(e.name, kMaxNameBytes, "name");
    io.i32(e.score, "score");
    io.raw(e.token, "token");
}

template <class Io>
void serialize(Io& io, Handover& m) {
    boundedList(io, m.players, 1, kMaxPlayers, "players");
}

template <class Io>
void serialize(Io& io, Padding& m) {
    io.blob(m.filler, kMaxPaddingFillerBytes, "filler");
    io.check(!m.filler.empty(), "filler", "empty");
    // Zeros only: a filler carries nothing, so nothing can hide in it.
    bool zeros = true;
    for (uint8_t b : m.filler) zeros = zeros && b == 0;
    io.check(zeros, "filler", "not all zero");
}

template <class Io>
void serialize(Io& io, Bye& m) {
    enumU8(io, m.reason, 1, kByeReasonMax, "reason");
}

template <class Io>
void serialize(Io& io, AuthStart& m) {
    io.raw(m.client_nonce, "client_nonce");
}

template <class Io>
void serialize(Io& io, AuthReply& m) {
    io.raw(m.host_nonce, "host_nonce");
    io.text(m.session, kMaxNameBytes, "session");
    io.raw(m.host_share, "host_share");
}

template <class Io>
void serialize(Io& io, AuthFinish& m) {
    io.raw(m.client_share, "client_share");
    io.raw(m.client_confirm, "client_confirm");
}

template <class Io>
void serialize(Io& io, AuthConfirm& m) {
    io.raw(m.host_confirm, "host_confirm");
}

// --- framed messages and the receive table ---

// One row per message type: who may send it, on which channel, how big it may be.
struct ReceiveRule {
    MessageType type = MessageType::None;
    const char* name = "";
    Direction direction = Direction::Either;
    Channel channel = Channel::Control;
    size_t max_bytes = 0;  // whole message, header included
};

// The rule for a type, or nullptr for None and unknown values.
const ReceiveRule* receiveRule(uint8_t type);
MessageType messageType(const Message& m);

// Whether a connection that has not completed the handshake may deliver this type: the
// host takes only Hello/Ping/Pong/Bye before it sent Welcome, and a peer only
// Welcome/Refuse/Ping/Pong/Bye before it got one (PROTOCOL.md, "Authority").
bool allowedBeforeWelcome(MessageType type, Direction received);

struct Decoded {
    bool ok = false;
    MessageType type = MessageType::None;  // known even for some failures (e.g. BadVersion)
    Message message;
    DropReason reason = DropReason::None;
    std::string error;          // "Hello.view_width: outside [16, 4096]"
    uint16_t peer_version = 0;  // from the header; lets a host refuse naming both versions
};

// The framed bytes of a message, or empty if the message breaks its own bounds (a bug of
// the sender, never sent). Header flags are 0.
std::vector<uint8_t> encode(const Message& message);

// Parses one received packet. `expected` is the direction the receiver accepts (a host
// passes PeerToHost); `channel`, when known, must be the type's channel.
Decoded decode(std::span<const uint8_t> bytes, Direction expected,
               std::optional<Channel> channel = std::nullopt);
// Same, and counts a failure in `drops`.
Decoded decode(std::span<const uint8_t> bytes, Direction expected, std::optional<Channel> channel,
               DropCounters& drops, uint64_t now_us);

// move_x/move_y fixed point, clamped to [-1, 1].
int16_t moveToWire(float v);
float moveFromWire(int16_t v);

}  // namespace lantern::net
