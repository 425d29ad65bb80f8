// Beacon: the discovery datagram every peer broadcasts twice a second on plain UDP (not
// ENet) so that peers of one session find each other and agree on a host (DESIGN §6,
// PROTOCOL.md "Discovery and election"). It has its own magic ('L','N','B','C'), so an
// ENet packet or a stray datagram on the discovery port is never mistaken for one, and it
// carries nothing derived from a PIN: anyone on the LAN can read it.
// Contract: value types and pure functions over caller-owned bytes; no clock, no I/O, no
// globals, any thread. Decoding never throws or crashes on bad input: it names the field
// and the reason, like Wire.h's decode. Whether a beacon belongs to *our* session is the
// caller's check (Election), because the decoder does not know the session.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "net/Messages.h"
#include "net/Wire.h"

namespace lantern::net {

// 'L','N','B','C' in wire order: read as a little-endian u32 it is 0x43424E4C.
inline constexpr uint32_t kBeaconMagic = 0x43424E4Cu;
// UDP; one above the ENet default (47300) so a firewall rule can cover both.
inline constexpr uint16_t kDiscoveryPort = 47301;
inline constexpr size_t kBeaconHeaderBytes = 6;  // magic u32, version u16
// Fixed fields plus both text length prefixes (texts empty): the shortest possible beacon.
inline constexpr size_t kMinBeaconBytes = 44;
inline constexpr size_t kMaxBeaconBytes = kMinBeaconBytes + 2 * kMaxNameBytes;  // 108
// Terms count elections, so a real one never gets near 2^31; refusing larger ones keeps
// "highest term seen + 1" from wrapping even when a hostile beacon bids high.
inline constexpr uint32_t kMaxTerm = 0x7FFFFFFFu;

// What the sender is doing. Election.h says when each is sent.
enum class BeaconRole : uint8_t {
    Discovering = 0,  // inside its discovery window: listening, not yet voting
    Electing = 1,     // window over, waiting for the expected winner's claim
    Host = 2,         // claims or holds the host role for `term`; `host_port` is its ENet port
    Peer = 3,         // follows the host `following` (joining or playing)
};
inline constexpr uint8_t kBeaconRoleMax = 3;
const char* beaconRoleName(BeaconRole role);

struct Beacon {
    std::string session;                        // text 1..32, UTF-8, no control bytes
    uint64_t machine_id = 0;                    // u64 != 0, random per process start
    std::string display_name;                   // text 0..32, UTF-8, no control bytes
    uint32_t score = 0;                         // u32 host score (0: cannot host, never elected)
    uint32_t term = 0;                          // u32 <= kMaxTerm; Host: its claim, >= 1;
                                                // others: the highest term this peer has seen
    BeaconRole role = BeaconRole::Discovering;  // u8 [0, 3]
    uint16_t host_port = 0;                     // u16: != 0 when Host, 0 otherwise
    uint64_t following = 0;                     // u64: != 0 when Peer, 0 otherwise
    uint64_t roster_hash = 0;                   // u64, opaque (the host's roster version)
    uint8_t player_count = 0;                   // u8 <= 8: players this machine brings/hosts
    bool operator==(const Beacon&) const = default;
};

// Where a datagram came from: IPv4 address and UDP port in host byte order.
struct Ipv4Endpoint {
    uint32_t ip = 0;
    uint16_t port = 0;
    std::string ipText() const;  // "127.0.0.1"
    std::string text() const;    // "127.0.0.1:47301"
    bool operator==(const Ipv4Endpoint&) const = default;
};

// The beacon body after magic and version; the field order below IS the wire layout. One
// function for both directions, so writer and reader cannot disagree on a field or a bound.
template <class Io>
void beaconText(Io& io, std::string& s, size_t min_bytes, const char* field) {
    // io.text refuses broken UTF-8 and control bytes (net/Utf8.h) with the byte offset and
    // the reason: names travel into logs, window titles and other peers' screens.
    io.text(s, kMaxNameBytes, field);
    io.check(s.size() >= min_bytes, field, "empty");
}

template <class Io>
void serialize(Io& io, Beacon& b) {
    io.u64(b.machine_id, "machine_id");
    io.check(b.machine_id != 0, "machine_id", "is 0 (no machine)");
    enumU8(io, b.role, 0, kBeaconRoleMax, "role");
    const bool host = b.role == BeaconRole::Host, peer = b.role == BeaconRole::Peer;
    io.u32(b.term, "term");
    io.check(b.term <= kMaxTerm, "term", "above 2^31 - 1");
    io.check(!host || b.term >= 1, "term", "is 0 for a host (terms start at 1)");
    io.u32(b.score, "score");
    io.u16(b.host_port, "host_port");
    io.check(host == (b.host_port != 0), "host_port", host ? "is 0 for a host" : "set, not a host");
    io.u64(b.following, "following");
    io.check(peer == (b.following != 0), "following", peer ? "is 0 for a peer" : "set, not a peer");
    io.check(b.following != b.machine_id, "following", "is the sender itself");
    io.u64(b.roster_hash, "roster_hash");
    io.u8(b.player_count, "player_count");
    io.check(b.player_count <= kMaxPlayers, "player_count", "above 8");
    beaconText(io, b.session, 1, "session");
    beaconText(io, b.display_name, 0, "display_name");
}

// The datagram, or empty if the beacon breaks its own bounds (a bug of the sender; never
// sent).
std::vector<uint8_t> encodeBeacon(const Beacon& beacon);

struct DecodedBeacon {
    bool ok = false;
    Beacon beacon;
    DropReason reason = DropReason::None;
    std::string error;          // "beacon.session: invalid UTF-8 at byte 3 (overlong encoding)"
    uint16_t peer_version = 0;  // from the header when magic matched: names the other version
};

// Checks, in order, stopping at the first failure: shorter than 6 → Truncated; magic ≠
// LNBC → BadMagic; version ≠ kProtocolVersion → BadVersion; longer than 108 → TooLarge;
// shorter than 44 → Truncated; a text length above 32 or past the end → BadLength; a value
// out of range → BadField; bytes left over → TrailingBytes.
DecodedBeacon decodeBeacon(std::span<const uint8_t> bytes);

}  // namespace lantern::net
