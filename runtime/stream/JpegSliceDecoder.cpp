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
    std::string reject_reason;
    SliceRect decoded_rect;  // where the slice in scratch goes; width 0: none

    bool create();
    bool loadTables(std::span<const uint8_t> bytes);
    bool decodeBand(std::span<const uint8_t> slice, const SliceRect& rect);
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
// The caller has checked that `rect` lies inside the frame.
bool JpegSliceDecoder::Impl::decodeBand(std::span<const uint8_t> slice, const SliceRect& rect) {
    reject_reason.clear();
    if (setjmp(errors.jump)) {
        jpeg_abort_decompress(&dinfo);
        return false;
    }
    jpeg_mem_src(&dinfo, slice.data(), static_cast<unsigned long>(slice.size()));
    jpeg_read_header(&dinfo, TRUE);
    // The header's rectangle is what the frame assembler and the present logic believe
    // this slice covers; a JPEG of another size would draw over (or leave) other tiles.
    if (dinfo.image_width != rect.width || dinfo.image_height != rect.height) {
        reject_reason = "the JPEG is " + std::to_string(dinfo.image_width) + "x" +
                        std::to_string(dinfo.image_height) + ", its slice header says " +
                        std::to_string(rect.width) + "x" + std::to_string(rect.height);
        jpeg_abort_decompress(&dinfo);
        return false;
    }
    if (dinfo.num_components != 3 || dinfo.progressive_mode) {
        reject_reason = "not a 3-component baseline JPEG";
        jpeg_abort_decompress(&dinfo);
        return false;
    }
    dinfo.out_color_space = JCS_EXT_RGBA;  // straight into the frame's layout
    const size_t pitch = size_t{rect.width} * 4;
    if (scratch.size() < pitch * rect.height) scratch.resize(pitch * rect.height);
    if (rows.size() < rect.height) rows.resize(rect.height);
    for (uint32_t i = 0; i < rect.height; ++i) rows[i] = scratch.data() + pitch * i;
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

Result<void> JpegSliceDecoder::decodeSlice(int quality, const SliceRect& rect,
                                           std::span<const uint8_t> slice,
                                           const RgbaFrameBuffer& frame) {
    if (frame.pixels == nullptr || frame.row_pitch < size_t{frame.width} * 4) {
        return m_impl->reject("the frame buffer is missing or its rows are too short");
    }
    if (Result<void> done = decode(quality, rect, slice, frame.width, frame.height); !done)
        return done;
    copyDecoded(frame);
    return {};
}

Result<void> JpegSliceDecoder::decode(int quality, const SliceRect& rect,
                                      std::span<const uint8_t> slice, uint32_t frame_width,
                                      uint32_t frame_height) {
    Impl& impl = *m_impl;
    impl.decoded_rect = {};
    // Built only on the way out with an error: a good slice allocates nothing.
    const auto at = [&rect] {
        return " (slice " + std::to_string(rect.width) + "x" + std::to_string(rect.height) +
               " at " + std::to_string(rect.x) + "," + std::to_string(rect.y) + ")";
    };
    if (!impl.created) return impl.reject("libjpeg decompressor not created");
    if (!hasTables(quality)) return impl.reject("no tables for quality " + std::to_string(quality));
    // Subtractions, so that no header value can overflow the check.
    if (rect.width == 0 || rect.height == 0 || rect.x >= frame_width ||
        rect.width > frame_width - rect.x || rect.y >= frame_height ||
        rect.height > frame_height - rect.y) {
        return impl.reject("the rectangle is not inside the " + std::to_string(frame_width) + "x" +
                           std::to_string(frame_height) + " frame" + at());
    }
    if (slice.empty() || slice.size() > kMaxSliceBytes) {
        return impl.reject("slice of " + std::to_string(slice.size()) + " bytes" + at());
    }
    if (carriesTables(slice)) return impl.reject("slice carries its own tables" + at());
    if (impl.loaded_quality != quality) {
        if (!impl.loadTables(impl.tables[size_t(quality)])) {
            return impl.reject(std::string("stored tables: ") + impl.errors.message);
        }
        impl.loaded_quality = quality;
    }
    if (!impl.decodeBand(slice, rect)) {
        const std::string why =
            impl.reject_reason.empty() ? std::string(impl.errors.message) : impl.reject_reason;
        return impl.reject(why + at());
    }
    impl.decoded_rect = rect;
    ++impl.stats.decoded;
    return {};
}

void JpegSliceDecoder::copyDecoded(const RgbaFrameBuffer& frame) const {
    const Impl& impl = *m_impl;
    const SliceRect& rect = impl.decoded_rect;
    if (rect.width == 0 || frame.pixels == nullptr || rect.x + rect.width > frame.width ||
        rect.y + rect.height > frame.height)
        return;  // nothing accepted, or a frame of another size: decode() checked that one
    const size_t pitch = size_t{rect.width} * 4;
    uint8_t* origin = frame.pixels + size_t{rect.x} * 4;
    for (uint32_t i = 0; i < rect.height; ++i) {
        std::memcpy(origin + (size_t{rect.y} + i) * frame.row_pitch,
                    impl.scratch.data() + pitch * i, pitch);
    }
}

const SliceDecodeStats& JpegSliceDecoder::stats() const {
    return m_impl->stats;
}

}  // namespace lantern::stream
