#include "stream/JpegSlicer.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <jerror.h>
#include <jpeglib.h>

#include "stream/JpegErrorManager.h"

namespace lantern::stream {
namespace {

// Slices aim below the budget by this much when predicted from earlier bands, so a
// prediction that is a little optimistic rarely costs a second encode.
constexpr double kPredictFill = 0.9;
// When a band comes out too big, the retry is cut to this share of the bytes it would
// need to fit, for the same reason.
constexpr double kShrinkFill = 0.95;
constexpr size_t kMinBudget = 64;          // below this not even the slice's headers fit
constexpr uint32_t kMaxDimension = 65500;  // JPEG's 16-bit size fields

// Growable byte store that libjpeg writes into directly. malloc/realloc rather than
// std::vector: growth happens inside a libjpeg callback, where an exception must not
// unwind through C frames, and resize() would zero-fill bytes about to be written.
struct ByteBuffer {
    uint8_t* data = nullptr;
    size_t size = 0;
    size_t capacity = 0;

    ByteBuffer() = default;
    ByteBuffer(const ByteBuffer&) = delete;
    ByteBuffer& operator=(const ByteBuffer&) = delete;
    ~ByteBuffer() { std::free(data); }

    bool reserve(size_t wanted) {
        if (wanted <= capacity) return true;
        const size_t grown = std::max({wanted, capacity * 2, size_t{4096}});
        void* moved = std::realloc(data, grown);
        if (moved == nullptr) return false;
        data = static_cast<uint8_t*>(moved);
        capacity = grown;
        return true;
    }
};

struct BufferDestination {
    jpeg_destination_mgr pub{};  // first member: libjpeg's pointer is our address
    ByteBuffer* out = nullptr;
};

BufferDestination& destinationOf(j_compress_ptr info) {
    return *reinterpret_cast<BufferDestination*>(info->dest);
}

void initDestination(j_compress_ptr info) {
    BufferDestination& dest = destinationOf(info);
    ByteBuffer& out = *dest.out;
    if (!out.reserve(out.size + 4096)) ERREXIT(info, JERR_OUT_OF_MEMORY);
    dest.pub.next_output_byte = out.data + out.size;
    dest.pub.free_in_buffer = out.capacity - out.size;
}

// libjpeg filled everything from the write position to the end: grow and go on.
boolean emptyOutputBuffer(j_compress_ptr info) {
    BufferDestination& dest = destinationOf(info);
    ByteBuffer& out = *dest.out;
    out.size = out.capacity;
    if (!out.reserve(out.capacity * 2)) ERREXIT(info, JERR_OUT_OF_MEMORY);
    dest.pub.next_output_byte = out.data + out.size;
    dest.pub.free_in_buffer = out.capacity - out.size;
    return TRUE;
}

void termDestination(j_compress_ptr info) {
    BufferDestination& dest = destinationOf(info);
    dest.out->size = dest.out->capacity - dest.pub.free_in_buffer;
}

struct SliceRecord {
    uint32_t x = 0;
    uint32_t y = 0;
    uint32_t width = 0;
    uint32_t height = 0;
    size_t offset = 0;
    size_t size = 0;
};

Result<void> checkInput(const RgbaFrameView& frame, const SliceConfig& config) {
    if (frame.pixels == nullptr || frame.width == 0 || frame.height == 0 ||
        frame.width > kMaxDimension || frame.height > kMaxDimension) {
        return makeError("jpeg slicer: frame " + std::to_string(frame.width) + "x" +
                         std::to_string(frame.height) + " is empty or too large");
    }
    if (frame.row_pitch < size_t{frame.width} * 4) {
        return makeError("jpeg slicer: row pitch " + std::to_string(frame.row_pitch) +
                         " is less than width*4");
    }
    if (config.quality < kMinQuality || config.quality > kMaxQuality) {
        return makeError("jpeg slicer: quality " + std::to_string(config.quality) + " is outside " +
                         std::to_string(kMinQuality) + ".." + std::to_string(kMaxQuality));
    }
    if (config.byte_budget < kMinBudget) {
        return makeError("jpeg slicer: byte budget " + std::to_string(config.byte_budget) +
                         " is below " + std::to_string(kMinBudget));
    }
    return {};
}

// How many of the next units (MCU rows of a band, or kTileGrid columns of a tile) fit
// `target` bytes by their costs in the last frame; at least one. Where costs run out
// (unknown, 0), `fallback` units are guessed.
uint32_t predictCount(std::span<const double> costs, double target, uint32_t fallback) {
    double sum = 0.0;
    uint32_t count = 0;
    while (count < costs.size()) {
        const double cost = costs[count];
        if (cost <= 0.0) break;  // unknown from here: fall back
        if (count > 0 && sum + cost > target) return count;
        sum += cost;
        ++count;
    }
    const auto left = uint32_t(costs.size());
    if (count == left) return count;
    return std::clamp(std::max(count, fallback), 1u, left);
}

// The retry after a slice of `count` units came out `size` bytes, over `budget`.
uint32_t shrinkCount(uint32_t count, size_t size, size_t budget) {
    const auto fit = uint32_t(double(count) * double(budget) * kShrinkFill / double(size));
    return std::clamp(fit, 1u, count - 1);
}

}  // namespace

struct JpegSlicer::Impl {
    jpeg_compress_struct cinfo{};
    detail::JpegErrorManager errors;
    BufferDestination destination;
    bool created = false;
    int loaded_quality = 0;  // quality whose tables cinfo holds, all marked as sent
    std::array<std::unique_ptr<JpegTables>, kMaxQuality + 1> tables;
    ByteBuffer tables_bytes;
    ByteBuffer slice_bytes;
    ByteBuffer whole_bytes;
    std::vector<JSAMPROW> row_pointers;
    std::vector<SliceRecord> records;
    std::vector<JpegSlice> slices;
    SliceCostHistory own_costs;  // encode()'s; encodeRows() uses the caller's
    // During one encode: the history in use and the band guess where costs are unknown.
    SliceCostHistory* history = &own_costs;
    uint32_t fallback_rows = 2;

    bool create();
    bool selectQuality(int quality);
    bool buildTables(int quality);
    bool encodeBand(const RgbaFrameView& frame, uint32_t x, uint32_t y, uint32_t width,
                    uint32_t height, bool whole);
    void prepare(const RgbaFrameView& frame, Subsampling subsampling);
    void learnCost(uint32_t first_row, uint32_t rows, size_t size);
    bool cutBands(const RgbaFrameView& frame, const SliceConfig& config, RowRange range,
                  SlicedFrame& out);
    bool cutTiles(const RgbaFrameView& frame, uint32_t row, uint32_t y, uint32_t height,
                  size_t budget, SlicedFrame& out);
    Error libjpegError(const char* what) const {
        return makeError(std::string("jpeg slicer: ") + what + ": " + errors.message);
    }
};

bool JpegSlicer::Impl::create() {
    cinfo.err = detail::installErrorManager(errors);
    if (setjmp(errors.jump)) {
        jpeg_destroy_compress(&cinfo);
        return false;
    }
    jpeg_create_compress(&cinfo);
    cinfo.in_color_space = JCS_EXT_RGBA;  // libjpeg-turbo reads RGBA8 directly, no copy
    cinfo.input_components = 4;
    jpeg_set_defaults(&cinfo);
    // No JFIF APP0 (18 bytes a slice): 3 components with ids 1..3 decode as YCbCr.
    cinfo.write_JFIF_header = FALSE;
    // Standard Huffman tables: optimized ones would differ per slice and so would have
    // to travel in every slice, which is what abbreviated streams avoid.
    cinfo.optimize_coding = FALSE;
    destination.pub.init_destination = initDestination;
    destination.pub.empty_output_buffer = emptyOutputBuffer;
    destination.pub.term_destination = termDestination;
    cinfo.dest = &destination.pub;
    created = true;
    return true;
}

bool JpegSlicer::Impl::selectQuality(int quality) {
    if (loaded_quality == quality) return true;
    if (setjmp(errors.jump)) return false;
    jpeg_set_quality(&cinfo, quality, TRUE);
    // Peers already hold this quality's tables from its blob: keep them out of slices.
    jpeg_suppress_tables(&cinfo, TRUE);
    loaded_quality = quality;
    return true;
}

// On success the caller records cinfo's tables as `quality` (not done here: a value
// set after setjmp in this frame could be clobbered by the longjmp).
bool JpegSlicer::Impl::buildTables(int quality) {
    loaded_quality = 0;  // unknown until the tables are written
    tables_bytes.size = 0;
    destination.out = &tables_bytes;
    if (setjmp(errors.jump)) return false;
    jpeg_set_quality(&cinfo, quality, TRUE);
    // jpeg_write_tables writes only tables not yet marked sent: the Huffman tables are
    // the same for every quality, so without this only the first quality's blob would
    // carry DHT and a peer given another quality alone could not decode.
    jpeg_suppress_tables(&cinfo, FALSE);
    // Writes SOI, DQT, DHT, EOI and marks every table sent, so slices omit them.
    jpeg_write_tables(&cinfo);
    return true;
}

// Encodes the rectangle (x, y, width, height) of the frame as one JPEG appended to the
// slice store (or, `whole`, to the baseline store with tables).
bool JpegSlicer::Impl::encodeBand(const RgbaFrameView& frame, uint32_t x, uint32_t y,
                                  uint32_t width, uint32_t height, bool whole) {
    const uint8_t* origin = frame.pixels + size_t{x} * 4;
    for (uint32_t i = 0; i < height; ++i) {
        row_pointers[i] = const_cast<JSAMPROW>(origin + (size_t{y} + i) * frame.row_pitch);
    }
    destination.out = whole ? &whole_bytes : &slice_bytes;
    // Volatile: a local read after longjmp must not live in a register that libjpeg's
    // calls may have reused (gcc -Wclobbered under ASan flagged the reference here).
    volatile const size_t start = destination.out->size;
    if (setjmp(errors.jump)) {
        jpeg_abort_compress(&cinfo);
        destination.out->size = start;
        return false;
    }
    cinfo.image_width = width;
    cinfo.image_height = height;
    // write_all_tables only for the whole-frame baseline; it leaves them marked sent.
    jpeg_start_compress(&cinfo, whole ? TRUE : FALSE);
    while (cinfo.next_scanline < cinfo.image_height) {
        jpeg_write_scanlines(&cinfo, row_pointers.data() + cinfo.next_scanline,
                             cinfo.image_height - cinfo.next_scanline);
    }
    jpeg_finish_compress(&cinfo);
    return true;
}

// Sets sampling factors and sizes the row table and cost history for this frame;
// allocates only when the geometry grows or changes.
void JpegSlicer::Impl::prepare(const RgbaFrameView& frame, Subsampling subsampling) {
    const int factor = subsampling == Subsampling::k420 ? 2 : 1;
    cinfo.comp_info[0].h_samp_factor = factor;
    cinfo.comp_info[0].v_samp_factor = factor;
    for (int c = 1; c < 3; ++c) {
        cinfo.comp_info[c].h_samp_factor = 1;
        cinfo.comp_info[c].v_samp_factor = 1;
    }
    if (row_pointers.size() < frame.height) row_pointers.resize(frame.height);
}

void JpegSlicer::Impl::learnCost(uint32_t first_row, uint32_t rows, size_t size) {
    const double per_row = double(size) / rows;
    for (uint32_t i = 0; i < rows; ++i) history->row_cost[first_row + i] = per_row;
}

// Cuts the MCU rows of `range` into bands (and tiles), top to bottom; a band ends at
// the range's last row at the latest.
bool JpegSlicer::Impl::cutBands(const RgbaFrameView& frame, const SliceConfig& config,
                                RowRange range, SlicedFrame& out) {
    const uint32_t mcu = mcuHeight(config.subsampling);
    const size_t budget = config.byte_budget;
    const std::vector<double>& row_cost = history->row_cost;
    const uint32_t columns = history->columns;
    const uint32_t end =
        uint32_t(std::min<uint64_t>(frame.height, (uint64_t{range.first} + range.count) * mcu));
    uint32_t y = range.first * mcu;
    while (y < end) {
        const uint32_t first_row = y / mcu;
        const uint32_t rows_left = (end - y + mcu - 1) / mcu;
        const std::span<const double> costs(row_cost.data() + first_row, rows_left);
        uint32_t rows = predictCount(costs, double(budget) * kPredictFill, fallback_rows);
        uint32_t height = 0;
        for (;;) {
            height = std::min(rows * mcu, end - y);
            // A single row known to be over budget (last frame, or the try just made)
            // goes straight to column tiles.
            if (rows == 1 && columns > 1 && row_cost[first_row] > double(budget)) {
                if (!cutTiles(frame, first_row, y, height, budget, out)) return false;
                fallback_rows = 1;
                break;
            }
            const size_t start = slice_bytes.size;
            if (!encodeBand(frame, 0, y, frame.width, height, false)) return false;
            ++out.trial_encodes;
            const size_t size = slice_bytes.size - start;
            learnCost(first_row, rows, size);
            if (size <= budget || (rows == 1 && columns == 1)) {  // 1 column: cannot tile
                records.push_back({0, y, frame.width, height, start, size});
                const double per_row = double(size) / rows;
                fallback_rows = std::max(1u, uint32_t(double(budget) * kPredictFill / per_row));
                break;
            }
            slice_bytes.size = start;  // too big: drop it and cut a smaller band
            if (rows == 1) continue;   // its cost is now known over budget: tiles
            rows = shrinkCount(rows, size, budget);
        }
        y += height;
    }
    return true;
}

// Cuts the MCU row at y into column tiles on the kTileGrid grid, left to right, each
// as wide as its columns' costs allow; a tile over budget is re-cut narrower, down to
// one column, which is kept even if still over (flagged by the caller).
bool JpegSlicer::Impl::cutTiles(const RgbaFrameView& frame, uint32_t row, uint32_t y,
                                uint32_t height, size_t budget, SlicedFrame& out) {
    const uint32_t columns = history->columns;
    const std::span<double> costs(history->tile_cost.data() + size_t{row} * columns, columns);
    // Columns never tiled before get an even share of what the whole row cost.
    const double seed = history->row_cost[row] / double(columns);
    for (double& cost : costs) cost = cost > 0.0 ? cost : seed;
    double row_bytes = 0.0;
    uint32_t column = 0;
    while (column < columns) {
        const std::span<const double> left = costs.subspan(column);
        uint32_t count = predictCount(left, double(budget) * kPredictFill, 1);
        for (;;) {
            const uint32_t x = column * kTileGrid;
            const uint32_t width = std::min(count * kTileGrid, frame.width - x);
            const size_t start = slice_bytes.size;
            if (!encodeBand(frame, x, y, width, height, false)) return false;
            ++out.trial_encodes;
            const size_t size = slice_bytes.size - start;
            for (uint32_t i = 0; i < count; ++i) costs[column + i] = double(size) / count;
            if (size <= budget || count == 1) {
                records.push_back({x, y, width, height, start, size});
                row_bytes += double(size);
                column += count;
                break;
            }
            slice_bytes.size = start;
            count = shrinkCount(count, size, budget);
        }
    }
    history->row_cost[row] = row_bytes;  // over budget as a band unless the content got cheaper
    ++out.tiled_rows;
    return true;
}

JpegSlicer::JpegSlicer() : m_impl(std::make_unique<Impl>()) {
    m_impl->create();
}

JpegSlicer::~JpegSlicer() {
    if (m_impl->created) jpeg_destroy_compress(&m_impl->cinfo);
}

const JpegTables* JpegSlicer::tables(int quality) {
    if (!m_impl->created || quality < kMinQuality || quality > kMaxQuality) return nullptr;
    std::unique_ptr<JpegTables>& cached = m_impl->tables[size_t(quality)];
    if (cached) return cached.get();
    if (!m_impl->buildTables(quality)) return nullptr;
    m_impl->loaded_quality = quality;
    const ByteBuffer& bytes = m_impl->tables_bytes;
    cached = std::make_unique<JpegTables>(
        JpegTables{quality, std::vector<uint8_t>(bytes.data, bytes.data + bytes.size)});
    return cached.get();
}

void SliceCostHistory::prepare(uint32_t width, uint32_t height, const SliceConfig& config) {
    const uint32_t mcu = mcuHeight(config.subsampling);
    const uint64_t wanted = uint64_t(width) << 32 | uint64_t(height) << 8 |
                            uint64_t(config.quality) << 1 | (mcu == 16 ? 1u : 0u);
    if (wanted == key) return;
    const uint32_t rows = (height + mcu - 1) / mcu;
    columns = (width + kTileGrid - 1) / kTileGrid;
    row_cost.assign(rows, 0.0);
    tile_cost.assign(size_t{rows} * columns, 0.0);
    key = wanted;
}

Result<SlicedFrame> JpegSlicer::encode(const RgbaFrameView& frame, const SliceConfig& config) {
    // Checked before prepare(), which sizes the history by the frame.
    if (Result<void> checked = checkInput(frame, config); !checked)
        return makeError(checked.error());
    m_impl->own_costs.prepare(frame.width, frame.height, config);
    const uint32_t mcu = mcuHeight(config.subsampling);
    Result<SlicedFrame> out =
        encodeRows(frame, config, {0, (frame.height + mcu - 1) / mcu}, m_impl->own_costs);
    if (out) m_impl->own_costs.fallback_rows = out->next_fallback_rows;
    return out;
}

Result<SlicedFrame> JpegSlicer::encodeRows(const RgbaFrameView& frame, const SliceConfig& config,
                                           RowRange rows, SliceCostHistory& history) {
    Impl& impl = *m_impl;
    if (Result<void> checked = checkInput(frame, config); !checked)
        return makeError(checked.error());
    const uint32_t mcu = mcuHeight(config.subsampling);
    const uint32_t frame_rows = (frame.height + mcu - 1) / mcu;
    if (rows.count == 0 || rows.first >= frame_rows || history.row_cost.size() != frame_rows ||
        history.columns != (frame.width + kTileGrid - 1) / kTileGrid) {
        return makeError("jpeg slicer: rows " + std::to_string(rows.first) + "+" +
                         std::to_string(rows.count) + " of a " + std::to_string(frame_rows) +
                         "-row frame, or a cost history not prepared for it");
    }
    if (!impl.created) return makeError("jpeg slicer: libjpeg compressor could not be created");
    SlicedFrame out;
    out.tables = tables(config.quality);
    if (out.tables == nullptr) return impl.libjpegError("building tables");
    if (!impl.selectQuality(config.quality)) return impl.libjpegError("setting quality");
    impl.prepare(frame, config.subsampling);
    impl.history = &history;
    impl.fallback_rows = std::max(1u, history.fallback_rows);
    impl.slice_bytes.size = 0;
    impl.records.clear();
    const bool cut = impl.cutBands(frame, config, rows, out);
    impl.history = &impl.own_costs;
    if (!cut) return impl.libjpegError("encoding a slice");
    out.next_fallback_rows = impl.fallback_rows;
    // Spans are built only now: the byte store may have moved while it grew.
    impl.slices.clear();
    for (const SliceRecord& record : impl.records) {
        const bool over = record.size > config.byte_budget;
        impl.slices.push_back({record.x,
                               record.y,
                               record.width,
                               record.height,
                               {impl.slice_bytes.data + record.offset, record.size},
                               over});
        out.total_bytes += record.size;
        out.over_budget_slices += over ? 1 : 0;
    }
    out.slices = impl.slices;
    return out;
}

Result<std::span<const uint8_t>> JpegSlicer::encodeWhole(const RgbaFrameView& frame,
                                                         const SliceConfig& config) {
    Impl& impl = *m_impl;
    if (Result<void> checked = checkInput(frame, config); !checked)
        return makeError(checked.error());
    if (!impl.created) return makeError("jpeg slicer: libjpeg compressor could not be created");
    if (tables(config.quality) == nullptr) return impl.libjpegError("building tables");
    if (!impl.selectQuality(config.quality)) return impl.libjpegError("setting quality");
    impl.prepare(frame, config.subsampling);
    impl.whole_bytes.size = 0;
    if (!impl.encodeBand(frame, 0, 0, frame.width, frame.height, true)) {
        return impl.libjpegError("encoding");
    }
    return std::span<const uint8_t>(impl.whole_bytes.data, impl.whole_bytes.size);
}

}  // namespace lantern::stream
