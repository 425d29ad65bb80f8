// ImageF: a linear float RGB image on the CPU (the reference's HDR radiance and the tiers'
// HDR targets), PFM read/write, and relMSE, the error the ReSTIR tiers are measured by.
// Contract: plain value type, owns its pixels; rows top to bottom, pixels left to right, 3
// floats (R, G, B) per pixel: rgb.size() == width * height * 3. The functions are pure or
// touch only the file named; any thread.
//
// PFM (Portable Float Map, "PF" colour): a text header "PF\n<w> <h>\n-1.0\n" then
// little-endian float32 RGB, rows bottom to top as the format has it. ImageMagick, GIMP,
// OpenCV, Python's imageio read it; writePfm/readPfm flip rows so ImageF stays top-down.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/Result.h"

namespace lantern {

struct ImageF {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<float> rgb;

    static ImageF make(uint32_t w, uint32_t h);
    bool valid() const { return rgb.size() == size_t{width} * height * 3; }
    const float* at(uint32_t x, uint32_t y) const { return &rgb[(size_t{y} * width + x) * 3]; }
};

// Errors name the file and say why (missing, not a colour PFM, big-endian, short).
Result<ImageF> readPfm(const std::filesystem::path& path);
// Does not create directories; errors name the file and the reason.
Result<void> writePfm(const std::filesystem::path& path, const ImageF& image);

// relMSE's ε: added to ref² so that black reference pixels do not divide by zero. On
// radiance scaled by the frame's exposure (what the tonemap maps; 1.0 is bright), where the
// night arena's median pixel is ~0.03 and its sky ~0.01: 1e-4 keeps pixels darker than ~0.01
// (near black after the tonemap) from dominating the mean while the rest count relatively.
// (The ReSTIR papers' 1e-2 assumes pixels near 1: here it would make relMSE an MSE.)
constexpr double kRelMseEpsilon = 1e-4;

// relMSE = mean over pixels and the 3 channels of (x - ref)^2 / (ref^2 + epsilon), both
// images multiplied by `scale` first (the exposure). Sizes must match (an error says
// which differ). `mask`, if given, has width * height entries; only pixels where it is true
// count (none: an error).
Result<double> relMse(const ImageF& x, const ImageF& ref, double scale = 1.0,
                      double epsilon = kRelMseEpsilon, const std::vector<bool>* mask = nullptr);

}  // namespace lantern
