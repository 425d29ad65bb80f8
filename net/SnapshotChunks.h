// SnapshotChunks: a game snapshot (opaque bytes, game/Snapshot.h) cut into SnapshotChunk
// messages and put back together (PROTOCOL.md, "Migration"). The host sends one snapshot
// twice a second to every peer so that whoever takes over after a host loss resumes the
// game where it was; a snapshot is ~8 KB, above the transport's 4096-byte packet bound,
// so it travels as chunks of 2048 bytes on the reliable, ordered control channel.
// Contract: pure value types; no clock, no I/O, any thread (the owner's). Memory is bounded
// by kMaxSnapshotBytes whatever arrives; a chunk that does not continue the snapshot being
// assembled is refused with a reason, never trusted.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "net/Messages.h"

namespace lantern::net {

// The chunks of one snapshot, in order; empty if `bytes` is empty or above
// kMaxSnapshotBytes (the caller logs that: the game grew beyond what migration carries).
std::vector<SnapshotChunk> chunkSnapshot(uint32_t snapshot_id, std::span<const uint8_t> bytes);

class SnapshotAssembler {
public:
    enum class Verdict : uint8_t {
        Partial,   // kept, more chunks to come
        Complete,  // this chunk finished a snapshot: latest() is it
        Refused,   // out of order, or inconsistent with the chunks before it (error())
    };
    // Chunk 0 of any id starts a new snapshot (an unfinished one is dropped: the host took a
    // newer one); chunk i > 0 must follow chunk i - 1 of the same id and size.
    Verdict add(const SnapshotChunk& chunk);

    bool hasSnapshot() const { return !m_latest.empty(); }
    const std::vector<uint8_t>& latest() const { return m_latest; }
    uint32_t latestId() const { return m_latest_id; }
    const std::string& error() const { return m_error; }
    uint64_t completed() const { return m_completed; }
    uint64_t refused() const { return m_refused; }

private:
    Verdict refuse(std::string why);

    std::vector<uint8_t> m_building;
    uint32_t m_building_id = 0;
    uint32_t m_building_total = 0;
    uint8_t m_next_index = 0;  // 0: nothing being built
    std::vector<uint8_t> m_latest;
    uint32_t m_latest_id = 0;
    std::string m_error;
    uint64_t m_completed = 0;
    uint64_t m_refused = 0;
};

}  // namespace lantern::net
