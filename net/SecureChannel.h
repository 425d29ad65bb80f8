// SecureChannel: sealing every ENet payload once a PIN's handshake agreed on keys
// (PROTOCOL.md, "Session security"): ChaCha20-Poly1305 (IETF) with one key per direction,
// an explicit 64-bit counter per (direction, channel) in each packet, and a sliding replay
// window per channel on the receiving side (the unreliable channels reorder, and a
// reliable retransmit must not fall out of a window that the frame channel moves).
//
// Contract: value types; no I/O, no clock; owned by one thread (the net thread, per
// connection). A packet that does not open is reported with its drop reason and never
// changes the window, so a forgery cannot move it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "net/Cpace.h"
#include "net/Wire.h"

namespace lantern::net {

// counter u64 + Poly1305 tag: Messages.h budgets the datagram with this.
inline constexpr size_t kSealCounterBytes = 8;
inline constexpr size_t kSealTagBytes = 16;
static_assert(kSealCounterBytes + kSealTagBytes == kAeadOverheadBytes);

// Which way a key goes; part of every nonce.
enum class SealDirection : uint8_t { ClientToHost = 0, HostToClient = 1 };

// The last kBits counters of one channel. Counters start at 1.
class ReplayWindow {
public:
    static constexpr uint64_t kBits = 1024;
    enum class Verdict : uint8_t { Fresh, Duplicate, TooOld };
    Verdict check(uint64_t counter) const;  // before the tag is checked: changes nothing
    void accept(uint64_t counter);          // after it verified
    uint64_t highest() const { return m_top; }

private:
    bool bit(uint64_t counter) const {
        return (m_bits[(counter % kBits) / 64] >> (counter % 64)) & 1;
    }
    uint64_t m_top = 0;  // highest accepted counter, 0: none yet
    std::array<uint64_t, kBits / 64> m_bits{};
};

// One direction's sender: counter u64 LE | ciphertext | tag.
class PacketSealer {
public:
    PacketSealer() = default;
    PacketSealer(const SessionKey& key, SealDirection direction)
        : m_key(key), m_direction(direction) {}
    ~PacketSealer() { wipe(m_key); }
    std::vector<uint8_t> seal(Channel channel, std::span<const uint8_t> plaintext);
    uint64_t nextCounter(Channel channel) const { return m_next[size_t(channel)]; }

private:
    SessionKey m_key{};
    SealDirection m_direction = SealDirection::ClientToHost;
    std::array<uint64_t, kChannelCount> m_next{1, 1, 1, 1};
};

// One direction's receiver.
struct Opened {
    DropReason reason = DropReason::None;  // None: `plaintext` is the packet's message
    std::vector<uint8_t> plaintext;
};

class PacketOpener {
public:
    PacketOpener() = default;
    PacketOpener(const SessionKey& key, SealDirection direction)
        : m_key(key), m_direction(direction) {}
    ~PacketOpener() { wipe(m_key); }
    // Replayed (duplicate or older than the window), Forged (too short, tag wrong: forged,
    // modified, another channel's or another connection's), or the plaintext.
    Opened open(Channel channel, std::span<const uint8_t> packet);

private:
    SessionKey m_key{};
    SealDirection m_direction = SealDirection::ClientToHost;
    std::array<ReplayWindow, kChannelCount> m_windows{};
};

}  // namespace lantern::net
