#include "stream/JpegSliceDecoder.h"

#include <array>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <jpeglib.h>

#include "stream/JpegErrorManager.h"

namespace lantern::stream {
namespace {

// Bounds any slice's claimed size before libjpeg allocates for it: a slice is one
// datagram, so anything near this is hostile or broken.
constexpr size_t kMaxSliceBytes = 64 * 1024;

// True if the stream defines quantization or Huffman tables. libjpeg would load them
// over the quality's shared tables and silently spoil the following slices, so a slice
// that carries tables is refused. Entropy data stuffs every 0xFF as FF 00, so these
// two-byte codes appear only as real markers.
bool carriesTables(std::span<const uint8_t> bytes) {
    for (size_t i = 0; i + 1 < bytes.size(); ++i) {
        if (bytes[i] == 0xFF && (bytes[i + 1] == 0xDB || bytes[i + 1] == 0xC4)) return true;
    }
    return false;
}

}  // namespace

struct JpegSliceDecoder::Impl {
    jpeg_decompress_struct dinfo{};
    detail::JpegErrorManager errors;
    bool created = false;
    // Quality whose tables dinfo holds now; 0 when unknown (after a rejection, to be
    // safe about what a failed parse left behind).
    int loaded_quality = 0;
    std::array<std::vector<uint8_t>, kMaxQuality + 1> tables;
    std::vector<uint8_t> scratch;  // one decoded slice, RGBA8, its width*4 a row
    std::vector<JSAMPROW> rows;
    SliceDecodeStats stats;
    // Why the last decode failed when libjpeg itself was happy (geometry checks).
    const char* reject_reason = nullptr;

    bool create();
    bool loadTables(std::span<const uint8_t> bytes);
    bool decodeBand(std::span<const uint8_t> slice, uint32_t x, uint32_t y,
                    const RgbaFrameBuffer& frame, uint32_t& width, uint32_t& height);
    Result<void> reject(const std::string& why) {
        ++stats.rejected;
        loaded_quality = 0;
        return makeError("jpeg slice rejected: " + why);
    }
};

bool JpegSliceDecoder::Impl::create() {
    dinfo.err = detail::installErrorManager(errors);
    if (setjmp(errors.jump)) {
        jpeg_destroy_decompress(&dinfo);
        return false;
    }
    jpeg_create_decompress(&dinfo);
    created = true;
    return true;
}

// Parses a tables-only stream; libjpeg keeps the tables for later abbreviated images.
bool JpegSliceDecoder::Impl::loadTables(std::span<const uint8_t> bytes) {
    if (setjmp(errors.jump)) {
        jpeg_abort_decompress(&dinfo);
        return false;
    }
    jpeg_mem_src(&dinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
    if (jpeg_read_header(&dinfo, FALSE) != JPEG_HEADER_TABLES_ONLY) {
        jpeg_abort_decompress(&dinfo);
        std::snprintf(errors.message, sizeof(errors.message), "not a tables-only stream");
        return false;
    }
    return true;
}

// Decodes into scratch only; the caller copies to the frame when this returns true.
bool JpegSliceDecoder::Impl::decodeBand(std::span<const uint8_t> slice, uint32_t x, uint32_t y,
                                        const RgbaFrameBuffer& frame, uint32_t& width,
                                        uint32_t& height) {
    reject_reason = nullptr;
    if (setjmp(errors.jump)) {
        jpeg_abort_decompress(&dinfo);
        return false;
    }
    jpeg_mem_src(&dinfo, slice.data(), static_cast<unsigned long>(slice.size()));
    jpeg_read_header(&dinfo, TRUE);
    if (dinfo.image_width == 0 || dinfo.image_width > frame.width - x || dinfo.image_height == 0 ||
        dinfo.image_height > frame.height - y || dinfo.num_components != 3 ||
        dinfo.progressive_mode) {
        reject_reason = "slice does not fit the frame at its position";
        jpeg_abort_decompress(&dinfo);
        return false;
    }
    width = dinfo.image_width;
    height = dinfo.image_height;
    dinfo.out_color_space = JCS_EXT_RGBA;  // straight into the frame's layout
    const size_t pitch = size_t{width} * 4;
    if (scratch.size() < pitch * height) scratch.resize(pitch * height);
    if (rows.size() < height) rows.resize(height);
    for (uint32_t i = 0; i < height; ++i) rows[i] = scratch.data() + pitch * i;
    jpeg_start_decompress(&dinfo);
    while (dinfo.output_scanline < dinfo.output_height) {
        jpeg_read_scanlines(&dinfo, rows.data() + dinfo.output_scanline,
                            dinfo.output_height - dinfo.output_scanline);
    }
    // Reads to EOI: a truncated slice warns here (premature end) and is rejected.
    jpeg_finish_decompress(&dinfo);
    return true;
}

JpegSliceDecoder::JpegSliceDecoder() : m_impl(std::make_unique<Impl>()) {
    m_impl->create();
}

JpegSliceDecoder::~JpegSliceDecoder() {
    if (m_impl->created) jpeg_destroy_decompress(&m_impl->dinfo);
}

Result<void> JpegSliceDecoder::setTables(int quality, std::span<const uint8_t> tables) {
    Impl& impl = *m_impl;
    if (quality < kMinQuality || quality > kMaxQuality) {
        return makeError("jpeg tables: quality " + std::to_string(quality) + " out of range");
    }
    if (!impl.created) return makeError("jpeg tables: libjpeg decompressor not created");
    if (tables.empty() || tables.size() > kMaxSliceBytes) {
        return makeError("jpeg tables: blob of " + std::to_string(tables.size()) +
                         " bytes is empty or too large");
    }
    if (!impl.loadTables(tables)) {
        impl.loaded_quality = 0;
        return makeError(std::string("jpeg tables for quality ") + std::to_string(quality) +
                         " rejected: " + impl.errors.message);
    }
    impl.tables[size_t(quality)].assign(tables.begin(), tables.end());
    impl.loaded_quality = quality;
    return {};
}

bool JpegSliceDecoder::hasTables(int quality) const {
    return quality >= kMinQuality && quality <= kMaxQuality &&
           !m_impl->tables[size_t(quality)].empty();
}

Result<void> JpegSliceDecoder::decodeSlice(int quality, uint32_t x, uint32_t y,
                                           std::span<const uint8_t> slice,
                                           const RgbaFrameBuffer& frame) {
    Impl& impl = *m_impl;
    if (!impl.created) return impl.reject("libjpeg decompressor not created");
    if (!hasTables(quality)) return impl.reject("no tables for quality " + std::to_string(quality));
    if (frame.pixels == nullptr || x >= frame.width || y >= frame.height ||
        frame.row_pitch < size_t{frame.width} * 4) {
        return impl.reject("slice at " + std::to_string(x) + "," + std::to_string(y) +
                           " is outside the frame");
    }
    if (slice.empty() || slice.size() > kMaxSliceBytes) {
        return impl.reject("slice of " + std::to_string(slice.size()) + " bytes");
    }
    if (carriesTables(slice)) return impl.reject("slice carries its own tables");
    if (impl.loaded_quality != quality) {
        if (!impl.loadTables(impl.tables[size_t(quality)])) {
            return impl.reject(std::string("stored tables: ") + impl.errors.message);
        }
        impl.loaded_quality = quality;
    }
    uint32_t width = 0;
    uint32_t height = 0;
    if (!impl.decodeBand(slice, x, y, frame, width, height)) {
        const char* why = impl.reject_reason ? impl.reject_reason : impl.errors.message;
        return impl.reject(std::string(why) + " (slice at " + std::to_string(x) + "," +
                           std::to_string(y) + ")");
    }
    const size_t pitch = size_t{width} * 4;
    uint8_t* origin = frame.pixels + size_t{x} * 4;
    for (uint32_t i = 0; i < height; ++i) {
        std::memcpy(origin + (size_t{y} + i) * frame.row_pitch, impl.scratch.data() + pitch * i,
                    pitch);
    }
    ++impl.stats.decoded;
    return {};
}

const SliceDecodeStats& JpegSliceDecoder::stats() const {
    return m_impl->stats;
}

}  // namespace lantern::stream
