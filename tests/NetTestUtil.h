// Valid sample messages for the net tests: one typical and one filled to every bound.
#pragma once

#include <string>
#include <vector>

#include "net/Wire.h"

namespace lantern::net::test {

inline RejoinToken token(uint8_t seed) {
    RejoinToken t{};
    for (size_t i = 0; i < t.size(); ++i) t[i] = uint8_t(seed + i * 17);
    return t;
}

inline std::vector<uint8_t> fakeJpeg(size_t n) {
    std::vector<uint8_t> b(n);
    for (size_t i = 0; i < n; ++i) b[i] = uint8_t(i * 31 + 7);
    return b;
}

inline std::vector<uint8_t> fakeTables(size_t n) {
    std::vector<uint8_t> b = fakeJpeg(n);
    b[0] = 0xFF, b[1] = 0xD8, b[n - 2] = 0xFF, b[n - 1] = 0xD9;
    return b;
}

inline FrameSlice sampleSlice() {
    FrameSlice s;
    s.view = 2;
    s.frame_id = 901;
    s.tick = 12345;
    s.last_input_applied = 77;
    s.slice_index = 3;
    s.slice_count = 12;
    s.view_width = 640;
    s.view_height = 360;
    s.x = 0, s.y = 48, s.width = 640, s.height = 16;
    s.quality = 70;
    s.render_done_us = 1000, s.readback_done_us = 1500, s.encode_done_us = 2600, s.send_us = 2700;
    s.jpeg = fakeJpeg(900);
    return s;
}

inline Input sampleInput() {
    Input in;
    in.sequence = 42;
    in.peer_time_us = 987654321;
    in.count = 3;
    in.samples[0] = {moveToWire(0.5f), moveToWire(-1.0f), 0.01f, -0.02f, kButtonJump};
    in.samples[1] = {moveToWire(1.0f), 0, 0.0f, 0.5f, kButtonBoost | kButtonInteract};
    in.samples[2] = {-kMoveScale, kMoveScale, -6.3f, 6.3f, 0};
    return in;
}

// The middle chunk of a 5000-byte snapshot (chunks of 2048: 2048, 2048, 904).
inline SnapshotChunk sampleChunk() {
    return SnapshotChunk{3600, 5000, 1, 3, fakeJpeg(kSnapshotChunkBytes)};
}

// N bytes counting up from `first`.
template <size_t N>
std::array<uint8_t, N> filled(uint8_t first) {
    std::array<uint8_t, N> a{};
    for (size_t i = 0; i < N; ++i) a[i] = uint8_t(first + i);
    return a;
}

// One valid message of every type, in MessageType order.
inline std::vector<Message> sampleMessages() {
    TelemetrySummary t{1000000, 58, 2, 1, 700, 3, 900, 2100, 30000, 45000, 9000, 16000, 800, 1500};
    return {
        Hello{kProtocolVersion, "laptop", 1280, 720, 16.0f / 9.0f, true, token(1),
              0x1234'5678'9abc'def0ull, 46, 2},
        Welcome{7, token(2), 60, 1, 1280, 720, {{8, 2}}},
        Refuse{RefuseReason::VersionMismatch, kProtocolVersion, "peer speaks 3, host speaks 2"},
        Resize{800, 600, 4.0f / 3.0f},
        sampleInput(),
        sampleSlice(),
        JpegTables{70, fakeTables(570)},
        Ping{5, 111},
        Pong{5, 111, 222, 260},
        t,
        Roster{{{7, "laptop", 3, PlayerState::Playing, 0xabcdull, 0},
                {9, "tablet", -1, PlayerState::Parked, 0x77ull, 3}},
               4242,
               0xabcdull},
        Bye{ByeReason::Quit},
        sampleChunk(),
        SeatTokens{true, {{7, token(3)}, {9, token(4)}}},
        Handover{{{0x77ull, 0, "tablet", 12, token(5)}, {0xabcdull, 1, "laptop 2", 0, token(6)}}},
        Padding{std::vector<uint8_t>(300, 0)},
        AuthStart{filled<16>(0x10)},
        AuthReply{filled<16>(0x20), "friday", filled<32>(0x30)},
        AuthFinish{filled<32>(0x40), filled<32>(0x50)},
        AuthConfirm{filled<32>(0x60)},
    };
}

// Every variable-length field at its bound, so the encoding is as long as it can be.
inline std::vector<Message> maximalMessages() {
    std::string name(kMaxNameBytes, 'n');
    FrameSlice s = sampleSlice();
    s.jpeg = fakeJpeg(kMaxSliceJpegBytes);
    Input in = sampleInput();
    in.count = kMaxInputsPerMessage;
    in.local_index = kMaxLocalPlayers - 1;
    Roster r;
    r.tick = ~0u;
    r.host_machine_id = ~0ull;
    SeatTokens tokens{true, {}};
    Handover handover;
    for (uint32_t i = 1; i <= kMaxPlayers; ++i) {
        r.players.push_back({i, name, -5, PlayerState::Parked, ~0ull, 7});
        tokens.seats.push_back({i, token(uint8_t(i))});
        handover.players.push_back({~0ull, 7, name, -5, token(uint8_t(i))});
    }
    return {
        Hello{kProtocolVersion, name, 4096, 4096, 5.0f, true, token(1), ~0ull, ~0u,
              kMaxLocalPlayers},
        Welcome{7, token(2), 1000, 7, 4096, 4096, {{~0u, 7}, {~0u, 7}, {~0u, 7}}},
        Refuse{RefuseReason::Full, kProtocolVersion, std::string(kMaxRefuseTextBytes, 't')},
        Resize{4096, 4096, 0.2f},
        in,
        s,
        JpegTables{100, fakeTables(kMaxJpegTablesBytes)},
        Ping{1, ~0ull},
        Pong{1, 2, 3, 4},
        TelemetrySummary{},
        r,
        Bye{ByeReason::ProtocolError},
        SnapshotChunk{~0u, kMaxSnapshotBytes, 0, kMaxSnapshotChunks, fakeJpeg(kSnapshotChunkBytes)},
        tokens,
        handover,
        Padding{std::vector<uint8_t>(kMaxPaddingFillerBytes, 0)},
        AuthStart{filled<16>(0xFF)},
        AuthReply{filled<16>(0xFF), name, filled<32>(0xFF)},
        AuthFinish{filled<32>(0xFF), filled<32>(0xFF)},
        AuthConfirm{filled<32>(0xFF)},
    };
}

inline Direction directionOf(MessageType type) {
    Direction d = receiveRule(uint8_t(type))->direction;
    return d == Direction::Either ? Direction::PeerToHost : d;
}

}  // namespace lantern::net::test
