// Fuzz target `snapshot`: game/Snapshot.h decodeSnapshot, then what a new host does
// with an accepted snapshot after a migration: restore it into a running game, tick
// and describe it. Byte 0 odd: the header's size and checksum are recomputed first,
// so mutations reach the payload's parser instead of dying at the checksum.
// An accepted snapshot must re-encode to the same bytes.
#include <algorithm>
#include <cstring>

#include "FuzzUtil.h"
#include "game/Simulation.h"

using namespace lantern::game;

namespace {

void reseal(std::vector<uint8_t>& b) {
    const auto size = uint32_t(b.size() - kSnapshotHeaderSize);
    for (int i = 0; i < 4; ++i) b[8 + i] = uint8_t(size >> (8 * i));
    uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a 64, as Snapshot.h documents
    for (size_t i = kSnapshotHeaderSize; i < b.size(); ++i) h = (h ^ b[i]) * 0x100000001B3ull;
    for (int i = 0; i < 8; ++i) b[12 + i] = uint8_t(h >> (8 * i));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    std::vector<uint8_t> bytes(data + 1, data + size);
    if ((data[0] & 1) != 0 && bytes.size() >= kSnapshotHeaderSize) reseal(bytes);
    SimulationState state;
    const Status status = decodeSnapshot(bytes, state);
    if (!status) return 0;
    LANTERN_FUZZ_CHECK(encodeSnapshot(state) == bytes, "re-encodes to other bytes");
    // One game kept across inputs, as a standby keeps its own until it takes over; a
    // snapshot of another seed or scale rebuilds the arena.
    static Simulation sim;
    const Status restored = sim.restoreSnapshot(bytes);
    LANTERN_FUZZ_CHECK(restored.ok(), "decodes but does not restore: %s", restored.error.c_str());
    LANTERN_FUZZ_CHECK(sim.stateHash() == hashState(state), "restored state differs");
    for (int t = 0; t < 2; ++t) sim.tick();
    FrameDescription frame = sim.describe(0.5f);
    (void)frame;
    return 0;
}
