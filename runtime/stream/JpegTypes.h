// Types shared by the JPEG slice encoder (host) and decoder (thin peer).
// Contract: plain value types and non-owning views; no libjpeg types leak out of
// runtime/stream/ (jpeglib.h stays private to the .cpp files). Any thread may use
// them; a view must not outlive the pixels it points at.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "net/Messages.h"

namespace lantern::stream {

// Quality range the adaptive controller may pick from (DESIGN §7, §9): below 40 the
// picture falls apart, above 90 a slice row rarely fits one datagram.
constexpr int kMinQuality = 40;
constexpr int kMaxQuality = 90;
constexpr int kDefaultQuality = 75;
// JPEG bytes per slice: exactly what one FrameSlice message may carry, so one slice
// plus its header, ENet's and the AEAD's fits one datagram (DESIGN §5: a fragmented
// unreliable packet is lost whole). Taken from the wire limit so the two cannot drift.
constexpr size_t kDefaultSliceBudget = net::kMaxSliceJpegBytes;

// Column tiles start on this grid and are this many pixels wide (the last one of a
// row may be narrower): the MCU width at 4:2:0, a whole number of MCUs at 4:4:4.
constexpr uint32_t kTileGrid = 16;

enum class Subsampling : uint8_t {
    k420,  // 2x2 chroma: 16-px MCU rows, the default for streamed views
    k444,  // full chroma: 8-px MCU rows, for text-heavy views
};

// Height in pixels of one MCU row: slices are cut only on these boundaries so each
// one is a self-contained JPEG whose blocks line up with the whole frame's.
constexpr uint32_t mcuHeight(Subsampling subsampling) {
    return subsampling == Subsampling::k420 ? 16u : 8u;
}

// Read-only RGBA8 pixels: rows top to bottom, 4 bytes a pixel, rowPitch bytes apart.
struct RgbaFrameView {
    const uint8_t* pixels = nullptr;
    uint32_t width = 0;
    uint32_t height = 0;
    size_t row_pitch = 0;
};

// Writable RGBA8 pixels, same layout; the decoder writes only whole bands of it.
struct RgbaFrameBuffer {
    uint8_t* pixels = nullptr;
    uint32_t width = 0;
    uint32_t height = 0;
    size_t row_pitch = 0;
};

// Where one slice goes in its frame, as its FrameSlice header says. The decoder checks
// the JPEG's own size (its SOF) against width x height and the rectangle against the
// frame: a slice whose JPEG disagrees with its header is corrupt, never drawn.
struct SliceRect {
    uint32_t x = 0;
    uint32_t y = 0;
    uint32_t width = 0;
    uint32_t height = 0;
};

// The DQT + DHT segments (as a tables-only JPEG: SOI, tables, EOI) that every slice of
// one quality level shares. Sent once per quality on the reliable control channel so
// slices need not repeat ~550 bytes each.
struct JpegTables {
    int quality = 0;
    std::vector<uint8_t> bytes;
};

}  // namespace lantern::stream
