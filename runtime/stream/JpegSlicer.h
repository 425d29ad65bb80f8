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
// internal locking. Several slicers may encode disjoint row ranges of one frame at once
// with encodeRows() and one shared SliceCostHistory (see there). After warm-up (the
// largest view and every quality used once) encode() allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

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
    // encodeRows(): the band height (MCU rows) to guess where no cost is known, as left
    // by this range's last band; the caller stores the frame's last range's into the
    // history (encode() does so itself).
    uint32_t next_fallback_rows = 0;

    bool withinBudget() const { return over_budget_slices == 0; }
};

// What each MCU row, and each kTileGrid column of a row cut into tiles, cost in the
// last frame of one geometry and settings: consecutive frames look alike, so this
// predicts band heights and tile widths that fit first time. A slicer keeps its own for
// encode(); the encoder pool keeps one per stream so that the prediction of a row does
// not depend on which worker encoded it last.
// Threads: prepare() alone, then any number of encodeRows() calls at once on disjoint
// row ranges: each writes only its own rows' entries and only reads fallback_rows.
struct SliceCostHistory {
    uint64_t key = 0;               // geometry and settings the costs belong to
    uint32_t columns = 0;           // kTileGrid columns of that geometry
    std::vector<double> row_cost;   // bytes per MCU row
    std::vector<double> tile_cost;  // bytes per column, rows x columns
    uint32_t fallback_rows = 2;     // MCU rows a band when no prediction is known

    // Forgets the costs when the geometry or settings differ (a resize, a quality
    // step): costs of another size or quality predict nothing. Allocates only then.
    void prepare(uint32_t width, uint32_t height, const SliceConfig& config);
};

// MCU rows [first, first + count) of a frame (clamped to its last row).
struct RowRange {
    uint32_t first = 0;
    uint32_t count = 0;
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

    // Same, for the MCU rows `rows` of the frame only, predicting from and learning into
    // `history`, which the caller has prepare()d for this frame. Slices carry frame
    // coordinates. Slices of consecutive ranges, concatenated, are a cut of the whole
    // frame like encode()'s (a band never crosses a range's edge).
    Result<SlicedFrame> encodeRows(const RgbaFrameView& frame, const SliceConfig& config,
                                   RowRange rows, SliceCostHistory& history);

    // One ordinary JPEG of the frame with its tables, same quality and Huffman tables:
    // the baseline the bench compares sliced bytes against (DESIGN §5).
    Result<std::span<const uint8_t>> encodeWhole(const RgbaFrameView& frame,
                                                 const SliceConfig& config);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace lantern::stream
