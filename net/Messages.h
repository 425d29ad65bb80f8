// Messages: every message of the Lantern wire protocol as a plain value type, with the
// limits that bound it (net/PROTOCOL.md is the spec; this file and Wire.h implement it).
// Contract: value types only; no I/O, no clock, no threads. Field comments give the
// wire type; bounds are the kConstants below and are enforced by the one serialize
// function per message in Wire.h, for writing and reading alike.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace lantern::net {

// 'L','N','T','N' in wire order: read as a little-endian u32 it is 0x4E544E4C.
inline constexpr uint32_t kMagic = 0x4E544E4Cu;
// 2: Hello carries the machine id and host score, Roster the machine and view of every
// player and its tick; SnapshotChunk, SeatTokens and Handover exist (host migration).
// 3: Padding (the adaptive controller's probe filler).
// 4: the PIN handshake (AuthStart, AuthReply, AuthFinish, AuthConfirm) and, with a PIN,
// every packet sealed (PROTOCOL.md, "Session security").
// 5: a thin peer brings up to 4 local players: Hello says how many, Welcome lists the
// players and views after the first, Input names the connection's local player it is for.
inline constexpr uint16_t kProtocolVersion = 5;
inline constexpr uint16_t kDefaultPort = 47300;  // UDP; `lantern host --port` changes it
inline constexpr size_t kHeaderBytes = 10;  // magic u32, version u16, type u8, flags u8, len u16

// One UDP datagram on the LAN: 1200 bytes stays under every MTU we expect (incl. IPv6
// tunnels). ENet adds at most 16 bytes for an unsequenced send (4 protocol header, 8
// command, 4 checksum); the session AEAD adds 24 (8-byte counter, 16-byte tag).
inline constexpr size_t kDatagramBytes = 1200;
inline constexpr size_t kEnetOverheadBytes = 16;
inline constexpr size_t kAeadOverheadBytes = 24;
inline constexpr size_t kMaxSliceMessageBytes =
    kDatagramBytes - kEnetOverheadBytes - kAeadOverheadBytes;  // 1160
inline constexpr size_t kSliceFixedBytes = 62;                 // FrameSlice without JPEG bytes
inline constexpr size_t kMaxSliceJpegBytes =
    kMaxSliceMessageBytes - kHeaderBytes - kSliceFixedBytes;  // 1088

inline constexpr size_t kMaxNameBytes = 32;
inline constexpr size_t kMaxRefuseTextBytes = 200;
inline constexpr size_t kMaxJpegTablesBytes = 2048;
inline constexpr size_t kMaxInputsPerMessage = 4;
inline constexpr size_t kMaxPlayers = 8;
// Players one connection brings (split-screen on a thin peer): what a machine allows
// locally (platform/InputRouter's kMaxLocalPlayers).
inline constexpr uint8_t kMaxLocalPlayers = 4;
inline constexpr uint16_t kMinViewSide = 16;
inline constexpr uint16_t kMaxViewSide = 4096;
inline constexpr float kMinAspect = 0.2f;
inline constexpr float kMaxAspect = 5.0f;
inline constexpr float kMaxLookDelta = 6.3f;  // radians per sample: more than a full turn is a lie
inline constexpr int16_t kMoveScale = 32767;  // move_x/move_y fixed point: value / 32767
inline constexpr uint16_t kMcuRows = 16;      // JPEG 4:2:0 MCU: slices are cut on this grid
inline constexpr uint16_t kMaxTickRateHz = 1000;
inline constexpr size_t kMaxSlicesPerFrame = 255;
// Host migration (PROTOCOL.md, "Migration"): a game snapshot (~8 KB with the default arena)
// travels as chunks of at most kSnapshotChunkBytes on the reliable control channel, so each
// message stays far below the transport's 4096-byte packet bound; a whole snapshot is at
// most kMaxSnapshotBytes (4096 fireflies, 8 players: under 64 KiB).
inline constexpr size_t kSnapshotChunkBytes = 2048;
inline constexpr size_t kMaxSnapshotChunks = 32;
inline constexpr size_t kMaxSnapshotBytes = kSnapshotChunkBytes * kMaxSnapshotChunks;  // 64 KiB

enum class MessageType : uint8_t {
    None = 0,  // never on the wire; "unknown" in a failed Decoded
    Hello = 1,
    Welcome = 2,
    Refuse = 3,
    Resize = 4,
    Input = 5,
    FrameSlice = 6,
    JpegTables = 7,
    Ping = 8,
    Pong = 9,
    TelemetrySummary = 10,
    Roster = 11,
    Bye = 12,
    SnapshotChunk = 13,
    SeatTokens = 14,
    Handover = 15,
    Padding = 16,
    AuthStart = 17,
    AuthReply = 18,
    AuthFinish = 19,
    AuthConfirm = 20,
};
inline constexpr uint8_t kMessageTypeCount = 21;  // including None

// Who sends it. A bitmask so a rule can allow both (Ping, Pong, Bye).
enum class Direction : uint8_t { PeerToHost = 1, HostToPeer = 2, Either = 3 };

// ENet channel ids (PROTOCOL.md, "Channels").
enum class Channel : uint8_t { Control = 0, Input = 1, Frames = 2, Telemetry = 3 };
inline constexpr uint8_t kChannelCount = 4;

using RejoinToken = std::array<uint8_t, 16>;
// The PIN handshake (PROTOCOL.md, "Session security"): random connection nonces, CPace
// shares (ristretto255 points) and key-confirmation tags.
using AuthNonce = std::array<uint8_t, 16>;
using AuthShare = std::array<uint8_t, 32>;
using AuthTag = std::array<uint8_t, 32>;

enum class RefuseReason : uint8_t {
    VersionMismatch = 1,
    Full = 2,
    BadHello = 3,
    AuthFailed = 4,
    ShuttingDown = 5,
};
inline constexpr uint8_t kRefuseReasonMax = 5;

enum class ByeReason : uint8_t {
    Quit = 1,
    Kicked = 2,
    Timeout = 3,
    HostShutdown = 4,
    ProtocolError = 5,
};
inline constexpr uint8_t kByeReasonMax = 5;

enum class PlayerState : uint8_t { Playing = 0, Parked = 1 };
inline constexpr uint8_t kPlayerStateMax = 1;

// Button bits of an input sample; the other bits must be zero.
inline constexpr uint8_t kButtonJump = 1u << 0;
inline constexpr uint8_t kButtonBoost = 1u << 1;
inline constexpr uint8_t kButtonInteract = 1u << 2;
inline constexpr uint8_t kButtonMask = kButtonJump | kButtonBoost | kButtonInteract;

struct Hello {                                     // peer -> host, control
    uint16_t protocol_version = kProtocolVersion;  // u16, must equal the header's
    std::string name;                              // u8 length + bytes, <= 32, no control bytes
    uint16_t view_width = 0;                       // u16 [16, 4096]
    uint16_t view_height = 0;                      // u16 [16, 4096]
    float aspect = 1.0f;                           // f32 [0.2, 5], display aspect (not pixels)
    bool has_rejoin_token = false;                 // u8 0/1
    RejoinToken rejoin_token{};                    // 16 bytes, present only when has_rejoin_token
    uint64_t machine_id = 1;    // u64 != 0: the sender's discovery id (random per process start)
    uint32_t host_score = 0;    // u32: the sender's host score (0: cannot host); picks the standby
    uint8_t local_players = 1;  // u8 [1, 4]: players on this connection (split-screen peer)
    bool operator==(const Hello&) const = default;
};

// A connection's local player after the first (Welcome::more).
struct WelcomeSeat {
    uint32_t player_id = 0;  // u32 != 0
    uint8_t view = 0;        // u8 < 8: the view id this player's FrameSlices carry
    bool operator==(const WelcomeSeat&) const = default;
};

struct Welcome {                 // host -> peer, control
    uint32_t player_id = 0;      // u32, != 0
    RejoinToken rejoin_token{};  // 16 bytes: show it again within 10 s to get the player back
    uint16_t tick_rate_hz = 60;  // u16 [1, 1000]
    uint8_t view = 0;            // u8 < 8: the view id FrameSlices will carry
    uint16_t view_width = 0;     // u16 [16, 4096]: the host may clamp the asked size
    uint16_t view_height = 0;
    // u8 count [0, 3], then each: local players 1.. of the connection (player_id, view is
    // local player 0's). One rejoin token covers them all.
    std::vector<WelcomeSeat> more;
    bool operator==(const Welcome&) const = default;
};

struct Refuse {                                    // host -> peer, control; layout frozen forever
    RefuseReason reason = RefuseReason::BadHello;  // u8 [1, 5]
    uint16_t host_version = kProtocolVersion;      // u16
    std::string text;                              // u8 length + bytes, <= 200
    bool operator==(const Refuse&) const = default;
};

struct Resize {  // peer -> host, control
    uint16_t view_width = 0;
    uint16_t view_height = 0;
    float aspect = 1.0f;
    bool operator==(const Resize&) const = default;
};

struct InputSample {
    int16_t move_x = 0;  // i16 [-32767, 32767] = [-1, 1]
    int16_t move_y = 0;
    float look_x = 0.0f;  // f32 finite, |v| <= 6.3 rad: a delta since the previous sample
    float look_y = 0.0f;
    uint8_t buttons = 0;  // u8, kButton* bits only
    bool operator==(const InputSample&) const = default;
};

struct Input {                  // peer -> host, input channel
    uint8_t local_index = 0;    // u8 < 4: which of the connection's players (Welcome order)
    uint32_t sequence = 0;      // u32 of samples[0], the newest; >= count
    uint64_t peer_time_us = 0;  // u64, the peer's monotonic clock when sent
    uint8_t count = 0;          // u8 [1, 4]
    std::array<InputSample, kMaxInputsPerMessage> samples{};  // samples[i] has sequence - i
    bool operator==(const Input&) const = default;
};

struct FrameSlice {                   // host -> peer, frames channel
    uint8_t view = 0;                 // u8 < 8
    uint32_t frame_id = 0;            // u32, grows per view
    uint32_t tick = 0;                // u32 simulation tick rendered
    uint32_t last_input_applied = 0;  // u32: this peer's newest input sequence in the frame
    uint8_t slice_index = 0;          // u8 < slice_count
    uint8_t slice_count = 0;          // u8 [1, 255]
    uint16_t view_width = 0;          // u16 [16, 4096]: the frame's rendered size (after scale)
    uint16_t view_height = 0;
    uint16_t x = 0, y = 0, width = 0, height = 0;  // u16 each: the tile, on the 16 px MCU grid
    uint8_t quality = 0;                           // u8 [1, 100]: selects the JpegTables
    uint64_t render_done_us = 0;                   // u64 x4, host clock, non-decreasing
    uint64_t readback_done_us = 0;
    uint64_t encode_done_us = 0;
    uint64_t send_us = 0;
    std::vector<uint8_t> jpeg;  // u16 length + bytes [1, 1088]: abbreviated JPEG (no tables)
    bool operator==(const FrameSlice&) const = default;
};

struct JpegTables {               // host -> peer, control (reliable: may span datagrams)
    uint8_t quality = 0;          // u8 [1, 100]
    std::vector<uint8_t> tables;  // u16 length + bytes [4, 2048]: SOI, DQT/DHT..., EOI
    bool operator==(const JpegTables&) const = default;
};

struct Ping {            // either direction, telemetry channel
    uint32_t id = 0;     // u32, echoed
    uint64_t t0_us = 0;  // u64 sender's clock at send
    bool operator==(const Ping&) const = default;
};

struct Pong {
    uint32_t id = 0;
    uint64_t t0_us = 0;  // echo of Ping.t0_us
    uint64_t t1_us = 0;  // responder's clock at Ping receipt
    uint64_t t2_us = 0;  // responder's clock at Pong send, >= t1
    bool operator==(const Pong&) const = default;
};

struct TelemetrySummary {  // peer -> host, telemetry channel; all u32
    uint32_t window_us = 0;
    uint32_t frames_complete = 0;
    uint32_t frames_partial = 0;
    uint32_t frames_dropped = 0;
    uint32_t slices_received = 0;
    uint32_t slices_lost = 0;
    uint32_t decode_p50_us = 0, decode_p95_us = 0;  // p50 <= p95 for every pair
    uint32_t input_to_photon_p50_us = 0, input_to_photon_p95_us = 0;
    uint32_t frame_age_p50_us = 0, frame_age_p95_us = 0;
    uint32_t rtt_p50_us = 0, rtt_p95_us = 0;
    bool operator==(const TelemetrySummary&) const = default;
};

struct RosterEntry {
    uint32_t player_id = 0;                    // u32 != 0
    std::string name;                          // u8 length + bytes <= 32
    int32_t score = 0;                         // i32
    PlayerState state = PlayerState::Playing;  // u8 [0, 1]
    uint64_t machine_id = 1;                   // u64 != 0: the machine the player plays on
    uint8_t view = 0;  // u8 < 8: a thin peer's FrameSlice view id; a host player's screen slot
    bool operator==(const RosterEntry&) const = default;
};

struct Roster {                        // host -> peer, control
    std::vector<RosterEntry> players;  // u8 count [0, 8]
    uint32_t tick = 0;                 // u32: the game tick the scores are from
    uint64_t host_machine_id = 1;      // u64 != 0: entries with this machine are the host's own
    bool operator==(const Roster&) const = default;
};

// One piece of a game snapshot (game/Snapshot.h bytes). Chunks of one snapshot go out in
// order on the reliable control channel; every chunk but the last has exactly
// kSnapshotChunkBytes; a new snapshot_id abandons an unfinished one (net/SnapshotChunks.h).
struct SnapshotChunk {          // host -> peer, control
    uint32_t snapshot_id = 0;   // u32: the tick the snapshot was taken at
    uint32_t total_bytes = 0;   // u32 [1, 65536]: the whole snapshot
    uint8_t chunk_index = 0;    // u8 < chunk_count
    uint8_t chunk_count = 0;    // u8 [1, 32] = ceil(total_bytes / 2048)
    std::vector<uint8_t> data;  // u16 length + bytes [1, 2048]
    bool operator==(const SnapshotChunk&) const = default;
};

struct SeatToken {
    uint32_t player_id = 0;  // u32 != 0
    RejoinToken token{};     // 16 bytes
    bool operator==(const SeatToken&) const = default;
};

// The seat tokens of every thin peer, sent only to the standby (the peer next in line to
// host), so that after a migration the new host can give each returning peer its player.
// standby = 0 (with no seats) tells a former standby that it is no longer one.
struct SeatTokens {                // host -> peer, control
    bool standby = false;          // u8 0/1
    std::vector<SeatToken> seats;  // u8 count [0, 8]; 0 when !standby
    bool operator==(const SeatTokens&) const = default;
};

struct HandoverEntry {
    uint64_t machine_id = 1;  // u64 != 0
    uint8_t local_index = 0;  // u8 < 8: which of that machine's players
    std::string name;         // u8 length + bytes <= 32
    int32_t score = 0;        // i32
    RejoinToken token{};      // 16 bytes: what that player's machine will rejoin with
    bool operator==(const HandoverEntry&) const = default;
};

// A host that stepped down (split heal) tells the winner who played on it and their scores,
// so its players move over with them (PROTOCOL.md, "Migration"). The host applies it only
// from a machine that beaconed as a host of the session (it never trusts a peer's word).
struct Handover {                        // peer -> host, control
    std::vector<HandoverEntry> players;  // u8 count [1, 8]
    bool operator==(const Handover&) const = default;
};

// Filler on the frames channel that probes whether the link carries more than it did
// (AdaptiveQuality's padding probe): a peer counts it and does nothing else.
inline constexpr size_t kMaxPaddingFillerBytes = kMaxSliceMessageBytes - kHeaderBytes - 2;
struct Padding {                  // host -> peer, frames (unreliable)
    std::vector<uint8_t> filler;  // u16 length + bytes [1, kMaxPaddingFillerBytes], all zero
    bool operator==(const Padding&) const = default;
};

struct Bye {  // either direction, control
    ByeReason reason = ByeReason::Quit;
    bool operator==(const Bye&) const = default;
};

// The PIN handshake. Sent in the clear (nothing in them can be tested against a PIN
// without a secret scalar), before any other message; handled by the net thread
// (net/SecureLink.h), never by the session code.
struct AuthStart {             // peer -> host, control
    AuthNonce client_nonce{};  // 16 random bytes
    bool operator==(const AuthStart&) const = default;
};

struct AuthReply {           // host -> peer, control
    AuthNonce host_nonce{};  // 16 random bytes
    std::string session;     // text <= 32: the host's session name (bound into the generator)
    AuthShare host_share{};  // 32 bytes: ristretto255 point y_h * G
    bool operator==(const AuthReply&) const = default;
};

struct AuthFinish {            // peer -> host, control
    AuthShare client_share{};  // 32 bytes: ristretto255 point y_c * G
    AuthTag client_confirm{};  // 32 bytes: keyed by the CPace secret
    bool operator==(const AuthFinish&) const = default;
};

struct AuthConfirm {         // host -> peer, control
    AuthTag host_confirm{};  // 32 bytes: keyed by the CPace secret
    bool operator==(const AuthConfirm&) const = default;
};

using Message = std::variant<Hello, Welcome, Refuse, Resize, Input, FrameSlice, JpegTables, Ping,
                             Pong, TelemetrySummary, Roster, Bye, SnapshotChunk, SeatTokens,
                             Handover, Padding, AuthStart, AuthReply, AuthFinish, AuthConfirm>;

}  // namespace lantern::net
