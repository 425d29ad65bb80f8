#include "net/SnapshotChunks.h"

#include <algorithm>

namespace lantern::net {

std::vector<SnapshotChunk> chunkSnapshot(uint32_t snapshot_id, std::span<const uint8_t> bytes) {
    std::vector<SnapshotChunk> out;
    if (bytes.empty() || bytes.size() > kMaxSnapshotBytes) return out;
    const size_t count = (bytes.size() + kSnapshotChunkBytes - 1) / kSnapshotChunkBytes;
    for (size_t i = 0; i < count; ++i) {
        SnapshotChunk c;
        c.snapshot_id = snapshot_id;
        c.total_bytes = uint32_t(bytes.size());
        c.chunk_index = uint8_t(i);
        c.chunk_count = uint8_t(count);
        const size_t first = i * kSnapshotChunkBytes;
        const size_t n = std::min(kSnapshotChunkBytes, bytes.size() - first);
        c.data.assign(bytes.begin() + std::ptrdiff_t(first),
                      bytes.begin() + std::ptrdiff_t(first + n));
        out.push_back(std::move(c));
    }
    return out;
}

SnapshotAssembler::Verdict SnapshotAssembler::refuse(std::string why) {
    m_error = std::move(why);
    ++m_refused;
    m_building.clear();
    m_next_index = 0;
    return Verdict::Refused;
}

SnapshotAssembler::Verdict SnapshotAssembler::add(const SnapshotChunk& c) {
    // The decoder (Wire.h) already checked sizes against total_bytes and the count; what is
    // left is continuity between chunks.
    if (c.chunk_index == 0) {
        m_building.clear();
        m_building.reserve(c.total_bytes);
        m_building_id = c.snapshot_id;
        m_building_total = c.total_bytes;
    } else if (m_next_index == 0) {
        return refuse("SnapshotChunk: chunk " + std::to_string(c.chunk_index) + " of snapshot " +
                      std::to_string(c.snapshot_id) + " without its first chunk");
    } else if (c.snapshot_id != m_building_id || c.total_bytes != m_building_total ||
               c.chunk_index != m_next_index) {
        return refuse("SnapshotChunk: chunk " + std::to_string(c.chunk_index) + " of snapshot " +
                      std::to_string(c.snapshot_id) + " does not continue chunk " +
                      std::to_string(m_next_index - 1) + " of snapshot " +
                      std::to_string(m_building_id));
    }
    if (m_building.size() + c.data.size() > m_building_total || c.data.size() > kSnapshotChunkBytes)
        return refuse("SnapshotChunk: more bytes than total_bytes");
    m_building.insert(m_building.end(), c.data.begin(), c.data.end());
    m_next_index = uint8_t(c.chunk_index + 1);
    if (c.chunk_index + 1u < c.chunk_count) return Verdict::Partial;
    if (m_building.size() != m_building_total)
        return refuse("SnapshotChunk: snapshot " + std::to_string(c.snapshot_id) + " ends after " +
                      std::to_string(m_building.size()) + " of " +
                      std::to_string(m_building_total) + " bytes");
    m_latest.swap(m_building);
    m_building.clear();
    m_latest_id = m_building_id;
    m_next_index = 0;
    ++m_completed;
    return Verdict::Complete;
}

}  // namespace lantern::net
