// Image8: an 8-bit RGBA image on the CPU, and PNG read/write for screenshots and goldens.
// Contract: plain value type, owns its pixels. Rows are top to bottom, pixels left to
// right, 4 bytes (R, G, B, A) per pixel, no padding: rgba.size() == width * height * 4.
// readPng/writePng are reentrant (stb keeps its failure reason thread-local) and may be
// called from any thread; they touch only the file named.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/Result.h"

namespace lantern {

struct Image8 {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<uint8_t> rgba;

    // A zero-filled (transparent black) image of the given size.
    static Image8 make(uint32_t w, uint32_t h);
    bool valid() const { return rgba.size() == size_t{width} * height * 4; }
};

// Any PNG (grey, palette, 16-bit, with or without alpha) comes back as RGBA8.
// Errors name the file and say why: missing, unreadable, not a PNG, corrupt.
Result<Image8> readPng(const std::filesystem::path& path);

// Writes RGBA8 with no colour-space chunk: the bytes are stored as given. Does not
// create directories; errors name the file and the reason.
Result<void> writePng(const std::filesystem::path& path, const Image8& image);

}  // namespace lantern
