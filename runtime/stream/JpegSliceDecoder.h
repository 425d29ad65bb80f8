// JpegSliceDecoder: the thin peer's side of JpegSlicer. Holds the tables blob of each
// quality it was given and decodes one abbreviated slice (a band or a column tile)
// into its rectangle of an RGBA8 frame buffer. A slice that never arrives simply
// leaves that rectangle's previous pixels
// (DESIGN §5: "a lost slice costs that tile until the next frame").
//
// Bad input (DESIGN §9): a corrupt or truncated slice, or one whose JPEG size differs
// from the rectangle its header names, is rejected with an error and counted; the frame buffer is
// not touched, because the slice is decoded into a private scratch band and copied only once
// libjpeg reports no error and no warning. libjpeg never aborts the process: errors longjmp back
// here.
//
// Ownership: owns its libjpeg decompressor, the tables and the scratch band; borrows
// the frame buffer for the duration of one decodeSlice() call.
// Threads: one decoder belongs to one decode-worker thread; not thread-safe (several
// decoders decode at once, each copying into the shared frame under its lock). After
// warm-up (largest slice seen once) decodeSlice() allocates nothing.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "core/Result.h"
#include "stream/JpegTypes.h"

namespace lantern::stream {

struct SliceDecodeStats {
    uint64_t decoded = 0;
    uint64_t rejected = 0;
};

class JpegSliceDecoder {
public:
    JpegSliceDecoder();
    ~JpegSliceDecoder();
    JpegSliceDecoder(const JpegSliceDecoder&) = delete;
    JpegSliceDecoder& operator=(const JpegSliceDecoder&) = delete;

    // Stores the tables of one quality (replacing any earlier blob of it) after checking
    // that it parses as a tables-only JPEG.
    Result<void> setTables(int quality, std::span<const uint8_t> tables);
    bool hasTables(int quality) const;

    // Decodes a slice made at `quality` into `rect`, the rectangle its header names. The
    // rectangle must lie inside the frame and the slice's own SOF must give exactly its
    // width and height. On error the frame is unchanged and rejected is counted.
    Result<void> decodeSlice(int quality, const SliceRect& rect, std::span<const uint8_t> slice,
                             const RgbaFrameBuffer& frame);

    // decodeSlice() in two steps, so that several decoders can decode at once and only
    // the copy needs the frame's lock: decode() checks the slice against a frame of
    // `frame_width` x `frame_height` and decodes it into this decoder's scratch (counted
    // as decoded or rejected there); copyDecoded() then writes the last slice decode()
    // accepted into its rectangle of `frame`, which must have that size.
    Result<void> decode(int quality, const SliceRect& rect, std::span<const uint8_t> slice,
                        uint32_t frame_width, uint32_t frame_height);
    void copyDecoded(const RgbaFrameBuffer& frame) const;

    const SliceDecodeStats& stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace lantern::stream
