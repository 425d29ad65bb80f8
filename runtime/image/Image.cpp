#include "image/Image.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include <stb_image.h>
#include <stb_image_write.h>

namespace lantern {
namespace {

constexpr std::array<uint8_t, 8> kPngSignature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::string describe(const std::filesystem::path& path) {
    return path.string();
}

Result<std::vector<uint8_t>> readFileBytes(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        return makeError(describe(path) + ": cannot read PNG: file does not exist");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        return makeError(describe(path) + ": cannot open for reading: " + std::strerror(errno));
    }
    std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
    if (in.bad()) return makeError(describe(path) + ": read error");
    return bytes;
}

void appendBytes(void* context, void* data, int size) {
    auto* out = static_cast<std::vector<uint8_t>*>(context);
    const auto* bytes = static_cast<const uint8_t*>(data);
    out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

Image8 Image8::make(uint32_t w, uint32_t h) {
    Image8 image;
    image.width = w;
    image.height = h;
    image.rgba.assign(size_t{w} * h * 4, 0);
    return image;
}

Result<Image8> readPng(const std::filesystem::path& path) {
    auto bytes = readFileBytes(path);
    if (!bytes) return makeError(bytes.error());
    // stb would happily decode JPEG or BMP too; goldens must be lossless PNGs, so a
    // mislabelled file is reported rather than silently accepted.
    if (bytes->size() < kPngSignature.size() ||
        !std::equal(kPngSignature.begin(), kPngSignature.end(), bytes->begin())) {
        return makeError(describe(path) + ": not a PNG file (bad signature, " +
                         std::to_string(bytes->size()) + " bytes)");
    }
    int w = 0;
    int h = 0;
    int channels_in_file = 0;
    stbi_uc* pixels = stbi_load_from_memory(bytes->data(), static_cast<int>(bytes->size()), &w, &h,
                                            &channels_in_file, 4);
    if (pixels == nullptr) {
        const char* reason = stbi_failure_reason();
        return makeError(describe(path) +
                         ": cannot decode PNG: " + (reason != nullptr ? reason : "unknown reason"));
    }
    Image8 image;
    image.width = static_cast<uint32_t>(w);
    image.height = static_cast<uint32_t>(h);
    image.rgba.assign(pixels, pixels + size_t{image.width} * image.height * 4);
    stbi_image_free(pixels);
    return image;
}

Result<void> writePng(const std::filesystem::path& path, const Image8& image) {
    if (image.width == 0 || image.height == 0 || !image.valid()) {
        return makeError(describe(path) + ": cannot write PNG: image is " +
                         std::to_string(image.width) + "x" + std::to_string(image.height) +
                         " with " + std::to_string(image.rgba.size()) + " bytes");
    }
    // Encode to memory first so I/O errors come from our own stream (with errno)
    // instead of stb's bare 0 return.
    std::vector<uint8_t> encoded;
    int stride = static_cast<int>(image.width * 4);
    if (stbi_write_png_to_func(appendBytes, &encoded, static_cast<int>(image.width),
                               static_cast<int>(image.height), 4, image.rgba.data(), stride) == 0) {
        return makeError(describe(path) + ": PNG encoding failed");
    }
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) {
        return makeError(describe(path) + ": cannot open for writing: " + std::strerror(errno));
    }
    out.write(reinterpret_cast<const char*>(encoded.data()),
              static_cast<std::streamsize>(encoded.size()));
    out.close();
    if (!out) return makeError(describe(path) + ": write failed: " + std::strerror(errno));
    return {};
}

}  // namespace lantern
