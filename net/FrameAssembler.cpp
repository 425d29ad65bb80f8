#include "net/FrameAssembler.h"

#include <algorithm>

namespace lantern::net {

const char* sliceVerdictName(SliceVerdict verdict) {
    switch (verdict) {
        case SliceVerdict::Decode:
            return "decode";
        case SliceVerdict::Superseded:
            return "superseded";
        case SliceVerdict::Duplicate:
            return "duplicate";
        case SliceVerdict::StaleSize:
            return "stale_size";
        case SliceVerdict::TooOld:
            return "too_old";
    }
    return "unknown";
}

FrameRecord* FrameAssembler::find(uint32_t frame_id) {
    for (FrameRecord& f : m_frames)
        if (f.frame_id == frame_id) return &f;
    return nullptr;
}

void FrameAssembler::resetGrid(uint16_t width, uint16_t height, uint32_t frame_id) {
    m_width = width;
    m_height = height;
    m_size_since = frame_id;
    m_blocks_x = (uint32_t(width) + kMcuRows - 1) / kMcuRows;
    m_blocks_y = (uint32_t(height) + kMcuRows - 1) / kMcuRows;
    m_block_frame.assign(size_t(m_blocks_x) * m_blocks_y, 0);
}

FrameRecord& FrameAssembler::track(const FrameSlice& s) {
    if (FrameRecord* f = find(s.frame_id)) return *f;
    FrameRecord r;
    r.frame_id = s.frame_id;
    r.tick = s.tick;
    r.last_input_applied = s.last_input_applied;
    r.width = s.view_width;
    r.height = s.view_height;
    r.quality = s.quality;
    r.slice_count = s.slice_count;
    r.render_done_us = s.render_done_us;
    r.readback_done_us = s.readback_done_us;
    r.encode_done_us = s.encode_done_us;
    r.send_us = s.send_us;
    r.got.assign(s.slice_count, false);
    auto at = std::find_if(m_frames.begin(), m_frames.end(),
                           [&](const FrameRecord& f) { return f.frame_id > s.frame_id; });
    at = m_frames.insert(at, std::move(r));
    FrameRecord& tracked = *at;
    const uint32_t id = tracked.frame_id;
    while (m_frames.size() > kTrackedFrames) {
        m_retired.push_back(std::move(m_frames.front()));
        m_frames.pop_front();
    }
    return *find(id);
}

bool FrameAssembler::coverNewer(const FrameSlice& s) const {
    const uint32_t bx0 = s.x / kMcuRows, by0 = s.y / kMcuRows;
    const uint32_t bx1 = (uint32_t(s.x) + s.width + kMcuRows - 1) / kMcuRows;
    const uint32_t by1 = (uint32_t(s.y) + s.height + kMcuRows - 1) / kMcuRows;
    for (uint32_t by = by0; by < std::min(by1, m_blocks_y); ++by)
        for (uint32_t bx = bx0; bx < std::min(bx1, m_blocks_x); ++bx)
            if (m_block_frame[size_t(by) * m_blocks_x + bx] > s.frame_id) return true;
    return false;
}

void FrameAssembler::fill(const FrameSlice& s) {
    const uint32_t bx0 = s.x / kMcuRows, by0 = s.y / kMcuRows;
    const uint32_t bx1 = (uint32_t(s.x) + s.width + kMcuRows - 1) / kMcuRows;
    const uint32_t by1 = (uint32_t(s.y) + s.height + kMcuRows - 1) / kMcuRows;
    for (uint32_t by = by0; by < std::min(by1, m_blocks_y); ++by)
        for (uint32_t bx = bx0; bx < std::min(bx1, m_blocks_x); ++bx)
            m_block_frame[size_t(by) * m_blocks_x + bx] = s.frame_id;
}

SliceVerdict FrameAssembler::accept(const FrameSlice& s, uint64_t receive_us) {
    if (!m_frames.empty() && m_frames.size() >= kTrackedFrames &&
        s.frame_id < m_frames.front().frame_id && find(s.frame_id) == nullptr)
        return SliceVerdict::TooOld;
    // DESIGN §4: what is older than the newest frame shown is not decoded.
    if (s.frame_id < m_newest_shown) return SliceVerdict::TooOld;
    if (s.view_width != m_width || s.view_height != m_height) {
        // A new size starts with a newer frame; slices of older frames at the old size
        // (late, unsequenced) must not be decoded into the new buffer.
        if (m_width != 0 && s.frame_id < m_size_since) return SliceVerdict::StaleSize;
        resetGrid(s.view_width, s.view_height, s.frame_id);
    }
    FrameRecord& f = track(s);
    if (f.slice_count != s.slice_count || s.slice_index >= f.got.size() || f.got[s.slice_index])
        return SliceVerdict::Duplicate;
    f.got[s.slice_index] = true;
    ++f.slices_received;
    if (f.first_receive_us == 0) f.first_receive_us = receive_us;
    f.last_receive_us = std::max(f.last_receive_us, receive_us);
    f.bytes += uint32_t(s.jpeg.size());
    if (coverNewer(s)) return SliceVerdict::Superseded;
    fill(s);
    ++f.slices_decoded;
    m_dirty = true;
    return SliceVerdict::Decode;
}

uint32_t FrameAssembler::presented(uint64_t now_us) {
    m_dirty = false;
    for (FrameRecord& f : m_frames) {
        if (f.slices_decoded > 0 && f.presented_us == 0) f.presented_us = now_us;
        if (f.slices_decoded > f.decoded_at_present) {
            f.last_presented_us = now_us;
            f.decoded_at_present = f.slices_decoded;
        }
        if (f.presented_us != 0) m_newest_shown = std::max(m_newest_shown, f.frame_id);
    }
    // Frames older than what is on screen take no more slices: their books are closed.
    while (!m_frames.empty() && m_frames.front().frame_id < m_newest_shown) {
        m_retired.push_back(std::move(m_frames.front()));
        m_frames.pop_front();
    }
    return m_newest_shown;
}

bool FrameAssembler::wholeFrame(uint32_t frame_id) const {
    return !m_block_frame.empty() && std::all_of(m_block_frame.begin(), m_block_frame.end(),
                                                 [&](uint32_t f) { return f == frame_id; });
}

std::vector<FrameRecord> FrameAssembler::takeRetired() {
    std::vector<FrameRecord> out;
    out.swap(m_retired);
    return out;
}

std::vector<FrameRecord> FrameAssembler::takeAll() {
    std::vector<FrameRecord> out = takeRetired();
    for (FrameRecord& f : m_frames) out.push_back(std::move(f));
    m_frames.clear();
    return out;
}

}  // namespace lantern::net
