#include "image/HdrImage.h"

#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace lantern {

ImageF ImageF::make(uint32_t w, uint32_t h) {
    ImageF image;
    image.width = w;
    image.height = h;
    image.rgb.assign(size_t{w} * h * 3, 0.0f);
    return image;
}

Result<void> writePfm(const std::filesystem::path& path, const ImageF& image) {
    if (!image.valid()) return makeError(path.string() + ": image size and pixels disagree");
    std::ofstream out(path, std::ios::binary);
    if (!out) return makeError(path.string() + ": cannot open for writing");
    static_assert(std::endian::native == std::endian::little, "PFM -1.0 means little-endian");
    out << "PF\n" << image.width << ' ' << image.height << "\n-1.0\n";
    const size_t row = size_t{image.width} * 3;
    for (uint32_t y = image.height; y-- > 0;)  // PFM rows go bottom to top
        out.write(reinterpret_cast<const char*>(&image.rgb[y * row]),
                  std::streamsize(row * sizeof(float)));
    if (!out) return makeError(path.string() + ": write failed");
    return {};
}

Result<ImageF> readPfm(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return makeError(path.string() + ": cannot open");
    std::string magic;
    uint32_t w = 0, h = 0;
    double scale = 0.0;
    in >> magic >> w >> h >> scale;
    if (magic != "PF") return makeError(path.string() + ": not a colour PFM (no 'PF' header)");
    if (!in || w == 0 || h == 0 || w > 16384 || h > 16384)
        return makeError(path.string() + ": bad PFM size");
    if (scale >= 0.0) return makeError(path.string() + ": big-endian PFM is not supported");
    in.get();  // the one whitespace byte after the scale
    ImageF image = ImageF::make(w, h);
    const size_t row = size_t{w} * 3;
    for (uint32_t y = h; y-- > 0;)
        in.read(reinterpret_cast<char*>(&image.rgb[y * row]), std::streamsize(row * sizeof(float)));
    if (!in) return makeError(path.string() + ": PFM shorter than its header says");
    return image;
}

Result<double> relMse(const ImageF& x, const ImageF& ref, double scale, double epsilon,
                      const std::vector<bool>* mask) {
    if (x.width != ref.width || x.height != ref.height || !x.valid() || !ref.valid()) {
        return makeError("relMSE: image " + std::to_string(x.width) + "x" +
                         std::to_string(x.height) + " vs reference " + std::to_string(ref.width) +
                         "x" + std::to_string(ref.height));
    }
    const size_t pixels = size_t{x.width} * x.height;
    if (mask != nullptr && mask->size() != pixels)
        return makeError("relMSE: mask has " + std::to_string(mask->size()) + " entries, not " +
                         std::to_string(pixels));
    double sum = 0.0;
    size_t counted = 0;
    for (size_t p = 0; p < pixels; ++p) {
        if (mask != nullptr && !(*mask)[p]) continue;
        for (size_t c = 0; c < 3; ++c) {
            const double a = double(x.rgb[p * 3 + c]) * scale;
            const double r = double(ref.rgb[p * 3 + c]) * scale;
            sum += (a - r) * (a - r) / (r * r + epsilon);
        }
        ++counted;
    }
    if (counted == 0) return makeError("relMSE: no pixel to compare (empty image or mask)");
    return sum / double(counted * 3);
}

}  // namespace lantern
