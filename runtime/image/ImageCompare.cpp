#include "image/ImageCompare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace lantern {
namespace {

bool sameSize(const Image8& a, const Image8& b) {
    return a.width == b.width && a.height == b.height && a.valid() && b.valid();
}

std::string formatMetric(double value, const char* format) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), format, value);
    return buffer;
}

std::string describeFailure(const CompareResult& result, const Image8& actual,
                            const Image8& expected, const GoldenTolerance& tolerance) {
    std::string message;
    if (result.size_mismatch) {
        message += "size mismatch: actual " + std::to_string(actual.width) + "x" +
                   std::to_string(actual.height) + ", golden " + std::to_string(expected.width) +
                   "x" + std::to_string(expected.height) + "; ";
    }
    message += "rmse " + formatMetric(result.rmse, "%.3f") + " (max " +
               formatMetric(tolerance.max_rmse, "%.3f") + "), share_over " +
               formatMetric(result.share_over, "%.5f") + " (max " +
               formatMetric(tolerance.max_share_over, "%.5f") + ", threshold " +
               std::to_string(tolerance.threshold) + "), max_diff " +
               std::to_string(result.max_diff);
    return message;
}

// Writes one output and appends its path (or why it could not be written) to `written`.
void writeOutput(const std::filesystem::path& path, const Image8& image, std::string& written) {
    auto result = writePng(path, image);
    if (!written.empty()) written += ", ";
    written += result ? path.string() : "(failed: " + result.error() + ")";
}

// A byte copy, not a re-encode, so the file beside the diff is exactly what is checked in.
void copyGolden(const std::filesystem::path& from, const std::filesystem::path& to,
                std::string& written) {
    std::error_code ec;
    std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing, ec);
    written += ", ";
    written +=
        ec ? "(failed to copy golden to " + to.string() + ": " + ec.message() + ")" : to.string();
}

void removeStaleOutputs(const std::filesystem::path& out_dir, const std::string& name) {
    std::error_code ec;
    for (const char* suffix : {".actual.png", ".diff.png", ".golden.png"}) {
        std::filesystem::remove(out_dir / (name + suffix), ec);
    }
}

}  // namespace

CompareResult compareImages(const Image8& a, const Image8& b, int threshold) {
    CompareResult result;
    if (!sameSize(a, b)) {
        result.size_mismatch = true;
        result.rmse = 255.0;
        result.share_over = 1.0;
        result.max_diff = 255;
        return result;
    }
    size_t pixel_count = size_t{a.width} * a.height;
    if (pixel_count == 0) return result;
    double sum_squares = 0.0;
    size_t over = 0;
    for (size_t p = 0; p < pixel_count; ++p) {
        int pixel_max = 0;
        for (size_t c = 0; c < 3; ++c) {
            int d = std::abs(int{a.rgba[p * 4 + c]} - int{b.rgba[p * 4 + c]});
            sum_squares += double(d) * d;
            pixel_max = std::max(pixel_max, d);
        }
        if (pixel_max > threshold) ++over;
        result.max_diff = std::max(result.max_diff, pixel_max);
    }
    result.rmse = std::sqrt(sum_squares / double(pixel_count * 3));
    result.share_over = double(over) / double(pixel_count);
    return result;
}

Image8 diffImage(const Image8& a, const Image8& b) {
    uint32_t width = std::max(a.width, b.width);
    uint32_t height = std::max(a.height, b.height);
    Image8 diff = Image8::make(width, height);
    bool a_ok = a.valid();
    bool b_ok = b.valid();
    for (uint32_t y = 0; y < height; ++y) {
        for (uint32_t x = 0; x < width; ++x) {
            uint8_t* out = &diff.rgba[(size_t{y} * width + x) * 4];
            bool in_both =
                a_ok && b_ok && x < a.width && y < a.height && x < b.width && y < b.height;
            if (!in_both) {
                out[0] = 255, out[1] = 0, out[2] = 255, out[3] = 255;
                continue;
            }
            const uint8_t* pa = &a.rgba[(size_t{y} * a.width + x) * 4];
            const uint8_t* pb = &b.rgba[(size_t{y} * b.width + x) * 4];
            for (int c = 0; c < 3; ++c) {
                out[c] = uint8_t(std::min(255, 4 * std::abs(int{pa[c]} - int{pb[c]})));
            }
            out[3] = 255;
        }
    }
    return diff;
}

Result<void> checkGolden(const Image8& actual, const std::filesystem::path& golden,
                         const std::filesystem::path& out_dir, const GoldenTolerance& tolerance) {
    std::string name = golden.stem().string();
    auto expected = readPng(golden);
    CompareResult result;
    if (expected) {
        result = compareImages(actual, *expected, tolerance.threshold);
        bool pass = !result.size_mismatch && result.rmse <= tolerance.max_rmse &&
                    result.share_over <= tolerance.max_share_over;
        if (pass) {
            removeStaleOutputs(out_dir, name);
            return {};
        }
    }
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    std::string written;
    writeOutput(out_dir / (name + ".actual.png"), actual, written);
    if (!expected) {
        std::filesystem::remove(out_dir / (name + ".diff.png"), ec);
        std::filesystem::remove(out_dir / (name + ".golden.png"), ec);
        return makeError("golden " + golden.string() + " unusable (" + expected.error() +
                         "); wrote " + written +
                         "; if the render is right, run tools/approve-goldens.sh");
    }
    writeOutput(out_dir / (name + ".diff.png"), diffImage(actual, *expected), written);
    copyGolden(golden, out_dir / (name + ".golden.png"), written);
    return makeError("golden " + golden.string() + " differs: " +
                     describeFailure(result, actual, *expected, tolerance) + "; wrote " + written);
}

}  // namespace lantern
