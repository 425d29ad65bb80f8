#include "Snapshot.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace lantern::game {
namespace {

constexpr uint8_t kMagic[4] = {'L', 'G', 'S', 'N'};
constexpr uint64_t kFnvOffset = 0xCBF29CE484222325ull;
constexpr uint64_t kFnvPrime = 0x100000001B3ull;

uint64_t fnv1a(uint64_t h, const uint8_t* data, size_t size) {
    for (size_t i = 0; i < size; ++i) h = (h ^ data[i]) * kFnvPrime;
    return h;
}

// The three archives share one transfer() per type, so what is written, hashed and read
// can never drift apart. Write and Hash only look at the values; Read fills them in.
class WriteArchive {
public:
    explicit WriteArchive(std::vector<uint8_t>& out) : m_out(out) {}
    void u64(uint64_t v) {
        for (int i = 0; i < 8; ++i) m_out.push_back(static_cast<uint8_t>(v >> (8 * i)));
    }
    void u32(uint32_t v) {
        for (int i = 0; i < 4; ++i) m_out.push_back(static_cast<uint8_t>(v >> (8 * i)));
    }
    void u8(uint8_t v) { m_out.push_back(v); }
    void bytes(const uint8_t* data, size_t size) { m_out.insert(m_out.end(), data, data + size); }

private:
    std::vector<uint8_t>& m_out;
};

class HashArchive {
public:
    void u64(uint64_t v) {
        uint8_t b[8];
        for (int i = 0; i < 8; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
        m_hash = fnv1a(m_hash, b, 8);
    }
    void u32(uint32_t v) {
        uint8_t b[4];
        for (int i = 0; i < 4; ++i) b[i] = static_cast<uint8_t>(v >> (8 * i));
        m_hash = fnv1a(m_hash, b, 4);
    }
    void u8(uint8_t v) { m_hash = fnv1a(m_hash, &v, 1); }
    void bytes(const uint8_t* data, size_t size) { m_hash = fnv1a(m_hash, data, size); }
    uint64_t hash() const { return m_hash; }

private:
    uint64_t m_hash = kFnvOffset;
};

class ReadArchive {
public:
    explicit ReadArchive(std::span<const uint8_t> in) : m_in(in) {}
    bool need(size_t n, const char* what) {
        if (!m_error.empty()) return false;
        if (m_in.size() - m_pos < n) {
            fail(std::string("truncated at byte ") + std::to_string(m_pos) + " reading " + what);
            return false;
        }
        return true;
    }
    uint64_t u64(const char* what) {
        if (!need(8, what)) return 0;
        uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(m_in[m_pos++]) << (8 * i);
        return v;
    }
    uint32_t u32(const char* what) {
        if (!need(4, what)) return 0;
        uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(m_in[m_pos++]) << (8 * i);
        return v;
    }
    uint8_t u8(const char* what) { return need(1, what) ? m_in[m_pos++] : 0; }
    void fail(std::string message) {
        if (m_error.empty()) m_error = std::move(message);
    }
    size_t position() const { return m_pos; }
    size_t remaining() const { return m_in.size() - m_pos; }
    const std::string& error() const { return m_error; }
    std::span<const uint8_t> take(size_t n, const char* what) {
        if (!need(n, what)) return {};
        auto s = m_in.subspan(m_pos, n);
        m_pos += n;
        return s;
    }

private:
    std::span<const uint8_t> m_in;
    size_t m_pos = 0;
    std::string m_error;
};

// Field adapters: one name per kind of field, for the writing side and the reading side.
template <typename A>
void field(A& a, uint64_t v, const char*) {
    a.u64(v);
}
template <typename A>
void field(A& a, uint32_t v, const char*) {
    a.u32(v);
}
template <typename A>
void field(A& a, uint8_t v, const char*) {
    a.u8(v);
}
template <typename A>
void field(A& a, bool v, const char*) {
    a.u8(v ? 1 : 0);
}
template <typename A>
void field(A& a, float v, const char*) {
    a.u32(std::bit_cast<uint32_t>(v));
}
template <typename A>
void field(A& a, glm::vec3 v, const char* what) {
    for (int i = 0; i < 3; ++i) field(a, v[i], what);
}
template <typename A>
void field(A& a, const std::string& s, const char*) {
    a.u8(static_cast<uint8_t>(s.size()));
    a.bytes(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

void field(ReadArchive& a, uint64_t& v, const char* what) {
    v = a.u64(what);
}
void field(ReadArchive& a, uint32_t& v, const char* what) {
    v = a.u32(what);
}
void field(ReadArchive& a, uint8_t& v, const char* what) {
    v = a.u8(what);
}
void field(ReadArchive& a, bool& v, const char* what) {
    const uint8_t b = a.u8(what);
    if (b > 1) a.fail(std::string(what) + ": boolean is " + std::to_string(b));
    v = b == 1;
}
void field(ReadArchive& a, float& v, const char* what) {
    v = std::bit_cast<float>(a.u32(what));
    if (!std::isfinite(v)) {
        a.fail(std::string(what) + ": not a finite number");
        v = 0.0f;
    }
}
void field(ReadArchive& a, glm::vec3& v, const char* what) {
    for (int i = 0; i < 3; ++i) field(a, v[i], what);
}
void field(ReadArchive& a, std::string& s, const char* what) {
    const uint8_t n = a.u8(what);
    if (n > kMaxPlayerName)
        a.fail(std::string(what) + ": longer than " + std::to_string(kMaxPlayerName) + " bytes");
    const auto b = a.take(n > kMaxPlayerName ? 0 : n, what);
    s.assign(reinterpret_cast<const char*>(b.data()), b.size());
}

template <typename A, typename V>
void count(A& a, const V& items, uint32_t, const char*) {
    a.u32(static_cast<uint32_t>(items.size()));
}
template <typename V>
void count(ReadArchive& a, V& items, uint32_t max, const char* what) {
    const uint32_t n = a.u32(what);
    if (n > max) {
        a.fail(std::string(what) + ": " + std::to_string(n) + " is more than " +
               std::to_string(max));
        return;
    }
    items.resize(a.error().empty() ? n : 0);
}

template <typename A, typename S>
void enumField(A& a, S& value, uint8_t max, const char* what) {
    if constexpr (std::is_same_v<A, ReadArchive>) {
        const uint8_t v = a.u8(what);
        if (v > max) a.fail(std::string(what) + ": value " + std::to_string(v) + " unknown");
        value = static_cast<std::remove_const_t<S>>(v > max ? 0 : v);
    } else {
        a.u8(static_cast<uint8_t>(value));
    }
}

template <typename A, typename P>
void transferPlayer(A& a, P& p) {
    field(a, p.id, "player.id");
    field(a, p.slot, "player.slot");
    field(a, p.name, "player.name");
    field(a, p.score, "player.score");
    field(a, p.last_sequence, "player.last_sequence");
    field(a, p.held.move_x, "player.move_x");
    field(a, p.held.move_y, "player.move_y");
    field(a, p.held.jump, "player.jump");
    field(a, p.held.boost, "player.boost");
    field(a, p.held.interact, "player.interact");
    field(a, p.jump_buffer, "player.jump_buffer");
    field(a, p.grounded, "player.grounded");
    field(a, p.in_water, "player.in_water");
    enumField(a, p.camera, 1, "player.camera");
    field(a, p.avatar.position, "player.position");
    field(a, p.avatar.velocity, "player.velocity");
    field(a, p.avatar.yaw, "player.yaw");
    field(a, p.avatar.pitch, "player.pitch");
    field(a, p.avatar.prev_position, "player.prev_position");
    field(a, p.avatar.prev_yaw, "player.prev_yaw");
    field(a, p.avatar.prev_pitch, "player.prev_pitch");
}

template <typename A, typename S>
void transferState(A& a, S& s) {
    field(a, s.config.seed, "config.seed");
    field(a, s.config.arena_scale, "config.arena_scale");
    field(a, s.config.firefly_count, "config.firefly_count");
    field(a, s.config.round_ticks, "config.round_ticks");
    field(a, s.config.intermission_ticks, "config.intermission_ticks");
    field(a, s.tick, "tick");
    field(a, s.rng_state, "rng_state");
    field(a, s.next_player_id, "next_player_id");
    field(a, s.round.number, "round.number");
    field(a, s.round.ticks_left, "round.ticks_left");
    field(a, s.round.running, "round.running");
    field(a, s.round.intermission_left, "round.intermission_left");
    count(a, s.players, kMaxPlayers, "players");
    for (auto& p : s.players) transferPlayer(a, p);
    count(a, s.fireflies, kMaxFireflies, "fireflies");
    for (auto& f : s.fireflies) {
        field(a, f.anchor, "firefly.anchor");
        field(a, f.seed, "firefly.seed");
        field(a, f.just_respawned, "firefly.just_respawned");
    }
}

// Far beyond any arena (at kMaxArenaScale its walls are 240 m from the centre), yet
// small enough that a tick's arithmetic stays finite and in range: a finite position of
// 1e35 m used to pass and overflow the collision grid's cell index (found by fuzzing).
constexpr float kMaxCoordinate = 1.0e5f;

bool withinWorld(glm::vec3 v) {
    return glm::all(glm::lessThanEqual(glm::abs(v), glm::vec3(kMaxCoordinate)));
}

// What the format cannot say by itself: the values must also make a sane game.
std::string checkConsistency(const SimulationState& s) {
    const GameConfig& c = s.config;
    if (c.arena_scale < 1 || c.arena_scale > kMaxArenaScale)
        return "config.arena_scale out of range";
    if (c.firefly_count != s.fireflies.size()) return "firefly count differs from config";
    if (s.round.ticks_left > c.round_ticks) return "round.ticks_left beyond the round length";
    if (s.round.intermission_left > c.intermission_ticks)
        return "round.intermission_left beyond the intermission";
    uint32_t slots_used = 0;
    PlayerId last = kNoPlayer;
    for (const Player& p : s.players) {
        if (p.id == kNoPlayer || p.id <= last || p.id >= s.next_player_id)
            return "player ids not increasing below next_player_id";
        if (p.slot >= kMaxPlayers || (slots_used >> p.slot) & 1u) return "player slot invalid";
        slots_used |= 1u << p.slot;
        last = p.id;
        if (std::abs(p.held.move_x) > 1.0f || std::abs(p.held.move_y) > 1.0f)
            return "player move axes beyond [-1, 1]";
        if (!withinWorld(p.avatar.position) || !withinWorld(p.avatar.prev_position) ||
            !withinWorld(p.avatar.velocity))
            return "player position or velocity beyond 1e5";
    }
    for (const Firefly& f : s.fireflies) {
        if (!withinWorld(f.anchor)) return "firefly anchor beyond 1e5";
    }
    return {};
}

}  // namespace

std::vector<uint8_t> encodeSnapshot(const SimulationState& state) {
    std::vector<uint8_t> out(kSnapshotHeaderSize, 0);
    WriteArchive payload(out);
    transferState(payload, state);
    const uint32_t size = static_cast<uint32_t>(out.size() - kSnapshotHeaderSize);
    const uint64_t sum = fnv1a(kFnvOffset, out.data() + kSnapshotHeaderSize, size);
    std::vector<uint8_t> header;
    WriteArchive h(header);
    h.bytes(kMagic, 4);
    h.u32(kSnapshotVersion);  // u16 version + u16 reserved (zero)
    h.u32(size);
    h.u64(sum);
    std::memcpy(out.data(), header.data(), kSnapshotHeaderSize);
    return out;
}

Status decodeSnapshot(std::span<const uint8_t> bytes, SimulationState& out) {
    if (bytes.size() < kSnapshotHeaderSize) {
        return {"snapshot: " + std::to_string(bytes.size()) + " bytes, shorter than its header"};
    }
    if (std::memcmp(bytes.data(), kMagic, 4) != 0) return {"snapshot: not a Lantern snapshot"};
    ReadArchive header(bytes.subspan(4, kSnapshotHeaderSize - 4));
    const uint32_t version = header.u32("version");
    const uint32_t size = header.u32("size");
    const uint64_t sum = header.u64("checksum");
    if ((version & 0xFFFFu) != kSnapshotVersion || (version >> 16) != 0) {
        return {"snapshot: version " + std::to_string(version & 0xFFFFu) + ", this build reads " +
                std::to_string(kSnapshotVersion)};
    }
    if (size != bytes.size() - kSnapshotHeaderSize) {
        return {"snapshot: header says " + std::to_string(size) + " payload bytes, got " +
                std::to_string(bytes.size() - kSnapshotHeaderSize) + " (truncated?)"};
    }
    const auto payload = bytes.subspan(kSnapshotHeaderSize);
    if (fnv1a(kFnvOffset, payload.data(), payload.size()) != sum) {
        return {"snapshot: checksum mismatch (corrupt)"};
    }
    SimulationState state;
    ReadArchive in(payload);
    transferState(in, state);
    if (!in.error().empty()) return {"snapshot: " + in.error()};
    if (in.remaining() != 0)
        return {"snapshot: " + std::to_string(in.remaining()) + " bytes left over"};
    if (std::string bad = checkConsistency(state); !bad.empty()) return {"snapshot: " + bad};
    out = std::move(state);
    return {};
}

uint64_t hashState(const SimulationState& state) {
    HashArchive a;
    transferState(a, state);
    return a.hash();
}

}  // namespace lantern::game
