// Snapshot: the game state as compact bytes for host migration (DESIGN §6), and the
// state hash that replays and tests compare. Contract: pure functions of a
// SimulationState, any thread. Format: "LGSN", u16 version, u16 reserved, u32 payload
// size, u64 FNV-1a of the payload, then the payload; every field explicit
// little-endian, every count bounded (players, names, fireflies), floats as IEEE bits.
// Decoding refuses, with a message, anything truncated, oversized, corrupt, of another
// version, non-finite or inconsistent, and never reads past the end.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "SimulationState.h"

namespace lantern::game {

inline constexpr uint16_t kSnapshotVersion = 1;
inline constexpr size_t kSnapshotHeaderSize = 20;

// The tiny result of an operation that may fail with a message (game/ may not use
// runtime's Result<T>).
struct [[nodiscard]] Status {
    std::string error;  // empty when it worked
    bool ok() const { return error.empty(); }
    explicit operator bool() const { return ok(); }
};

std::vector<uint8_t> encodeSnapshot(const SimulationState& state);
// On success `out` holds the decoded state (derived fields not yet filled in).
Status decodeSnapshot(std::span<const uint8_t> bytes, SimulationState& out);
// FNV-1a over the same fields a snapshot stores, without building the bytes.
uint64_t hashState(const SimulationState& state);

}  // namespace lantern::game
