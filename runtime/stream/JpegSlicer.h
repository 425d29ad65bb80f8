// JpegSlicer: cuts one RGBA8 view into JPEG slices that each fit one datagram
// (DESIGN §5). A slice is a full-width band of whole MCU rows, or, where one MCU row is
// still over budget (wide views, high quality), a column tile of that row. Every slice
// is an *abbreviated* baseline JPEG (no DQT/DHT): it decodes alone given the JpegTables
// blob of its quality, which is built once per quality, cached here and sent once to
// each peer.
//
// Ownership: owns its libjpeg compressor, the table cache and every output buffer.
// SlicedFrame and the spans in it point into those buffers and stay valid until the
// next encode()/encodeWhole() call or the slicer's destruction; tables() pointers
// stay valid for the slicer's lifetime.
// Threads: one slicer belongs to one encoder-pool worker; not thread-safe, no
// internal locking. After warm-up (the largest view and every quality used once)
// encode() allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "core/Result.h"
#include "stream/JpegTypes.h"

namespace lantern::stream {

struct SliceConfig {
    int quality = kDefaultQuality;  // kMinQuality..kMaxQuality
    Subsampling subsampling = Subsampling::k420;
    size_t byte_budget = kDefaultSliceBudget;  // JPEG bytes per slice, at most
};

// A band (x == 0, width == the frame's) or a column tile of one MCU row. Slices come
// in raster order and cover the frame exactly once.
struct JpegSlice {
    uint32_t x = 0;       // left column; a multiple of kTileGrid
    uint32_t y = 0;       // top row; a multiple of mcuHeight()
    uint32_t width = 0;   // multiple of kTileGrid except for a row's last tile
    uint32_t height = 0;  // multiple of mcuHeight() except for the frame's last row
    std::span<const uint8_t> bytes;
    bool over_budget = false;  // one kTileGrid-wide tile of one MCU row, still too big
};

struct SlicedFrame {
    const JpegTables* tables = nullptr;
    std::span<const JpegSlice> slices;
    size_t total_bytes = 0;           // sum of slice sizes (tables not included)
    uint32_t over_budget_slices = 0;  // > 0: the caller should lower quality
    uint32_t trial_encodes = 0;       // bands and tiles encoded, including ones cut again
    uint32_t tiled_rows = 0;          // MCU rows cut into column tiles

    bool withinBudget() const { return over_budget_slices == 0; }
};

class JpegSlicer {
public:
    JpegSlicer();
    ~JpegSlicer();
    JpegSlicer(const JpegSlicer&) = delete;
    JpegSlicer& operator=(const JpegSlicer&) = delete;

    // The tables blob of a quality (kMinQuality..kMaxQuality); built on first use,
    // then cached. nullptr for a quality out of range or if libjpeg failed (memory).
    const JpegTables* tables(int quality);

    // Slices a whole frame. Band heights adapt to content: a band that comes out over
    // budget is re-cut smaller, down to one MCU row; a single row still over budget is
    // cut into column tiles, narrower where the content costs more, down to one
    // kTileGrid column. Only such a single tile still over budget is kept flagged
    // over_budget and counted, so the caller lowers quality. Sizes are predicted from
    // the previous frame of the same geometry, so steady state encodes each slice once.
    // Errors: bad frame geometry or quality, or a libjpeg failure (message says which).
    Result<SlicedFrame> encode(const RgbaFrameView& frame, const SliceConfig& config);

    // One ordinary JPEG of the frame with its tables, same quality and Huffman tables:
    // the baseline the bench compares sliced bytes against (DESIGN §5).
    Result<std::span<const uint8_t>> encodeWhole(const RgbaFrameView& frame,
                                                 const SliceConfig& config);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace lantern::stream
