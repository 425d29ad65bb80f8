// FrameAssembler: the thin peer's bookkeeping between "a slice arrived" and "decode it"
// (DESIGN §4–5). It decides per slice whether decoding it can still change the picture
// (not when a newer frame already filled any block of its tile, nor for a duplicate, a
// size the view no longer has, or a frame far behind), and keeps per-frame delivery
// facts: slices received of slice_count, first/last arrival, header stage times. A frame
// is *complete* once every slice arrived and *partial* when it is retired (a newer frame
// was presented, or it aged out) with some missing.
// Contract: a value type owned by the peer's main thread; no clock reads (receive and
// present times are passed in), no I/O. Nothing a host sends can make it allocate beyond
// the view's block grid (<= 4096² / 16²) and kTrackedFrames frame records.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "net/Messages.h"

namespace lantern::net {

enum class SliceVerdict : uint8_t {
    Decode,      // new pixels: decode it
    Superseded,  // a newer frame already covers part of this tile
    Duplicate,   // the same slice of the same frame again
    StaleSize,   // rendered at a size the view has since left
    TooOld,      // older than the newest frame shown, or than every frame tracked
};
const char* sliceVerdictName(SliceVerdict verdict);

struct FrameRecord {
    uint32_t frame_id = 0;
    uint32_t tick = 0;
    uint32_t last_input_applied = 0;
    uint16_t width = 0, height = 0;
    uint8_t quality = 0;
    uint8_t slice_count = 0;
    uint8_t slices_received = 0;
    uint8_t slices_decoded = 0;  // accepted for decode (not superseded)
    uint32_t bytes = 0;          // JPEG bytes received
    uint64_t first_receive_us = 0, last_receive_us = 0;
    uint64_t render_done_us = 0, readback_done_us = 0, encode_done_us = 0, send_us = 0;
    uint64_t presented_us = 0;       // first present that showed any of it; 0 if never shown
    uint64_t last_presented_us = 0;  // the present that showed its last decoded slice
    uint8_t decoded_at_present = 0;  // slices_decoded as of last_presented_us
    std::vector<bool> got;           // per slice index
    bool complete() const { return slices_received == slice_count; }
};

class FrameAssembler {
public:
    static constexpr size_t kTrackedFrames = 8;  // frames in flight a peer keeps books on

    // `slice` is the decoded header (its jpeg bytes are not looked at).
    SliceVerdict accept(const FrameSlice& slice, uint64_t receive_us);
    // After a present: every tracked frame that contributed pixels and was not shown yet
    // is stamped `now_us`. Returns the newest frame id now on screen (0 if none).
    uint32_t presented(uint64_t now_us);
    // Frames no longer tracked, oldest first, moved out (for telemetry): those older than
    // the newest presented frame, or pushed out of the window.
    std::vector<FrameRecord> takeRetired();
    // Everything still tracked (at shutdown).
    std::vector<FrameRecord> takeAll();

    uint16_t width() const { return m_width; }
    uint16_t height() const { return m_height; }
    // The newest frame that has had a slice accepted since the last present.
    bool dirty() const { return m_dirty; }
    uint32_t newestShown() const { return m_newest_shown; }
    // Whether the newest frame tracked has all its slices.
    bool newestComplete() const { return !m_frames.empty() && m_frames.back().complete(); }
    // Whether every block of the view was last filled by `frame_id` (a whole frame).
    bool wholeFrame(uint32_t frame_id) const;

private:
    FrameRecord* find(uint32_t frame_id);
    FrameRecord& track(const FrameSlice& slice);
    void resetGrid(uint16_t width, uint16_t height, uint32_t frame_id);
    bool coverNewer(const FrameSlice& slice) const;
    void fill(const FrameSlice& slice);

    uint16_t m_width = 0, m_height = 0;
    uint32_t m_size_since = 0;  // first frame id at the current size
    uint32_t m_blocks_x = 0, m_blocks_y = 0;
    std::vector<uint32_t> m_block_frame;  // newest frame id decoded into each 16x16 block
    std::deque<FrameRecord> m_frames;     // ascending frame id
    std::vector<FrameRecord> m_retired;
    uint32_t m_newest_shown = 0;
    bool m_dirty = false;
};

}  // namespace lantern::net
