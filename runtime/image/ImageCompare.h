// Image comparison for golden-image tests: metrics, a visible diff, and checkGolden().
// Contract: pure functions over Image8 values (no ownership kept, no global state), safe
// from any thread; checkGolden() touches only the golden file it reads and the three
// files it may write in out_dir, so tests using distinct golden names may run in parallel.
// The workflow (where goldens live, how to approve) is in tests/golden/README.md.
#pragma once

#include <filesystem>

#include "core/Result.h"
#include "image/Image.h"

namespace lantern {

// Metrics use R, G and B only: alpha of a swapchain/readback is often undefined, and
// goldens are opaque renders. All values are in 0..255 units.
struct CompareResult {
    double rmse = 0.0;           // sqrt(mean over pixels and R,G,B of (a - b)^2)
    double share_over = 0.0;     // fraction of pixels whose largest R,G,B |a - b| > threshold
    int max_diff = 0;            // largest R,G,B |a - b| over the image
    bool size_mismatch = false;  // then rmse = 255, share_over = 1, max_diff = 255
};

CompareResult compareImages(const Image8& a, const Image8& b, int threshold = 8);

// |a - b| * 4 per channel (clamped), alpha 255, so a 1-2 LSB drift stays near black and
// real changes stand out. Sized max(a, b); texels outside either image are magenta.
Image8 diffImage(const Image8& a, const Image8& b);

// A render passes when both bounds hold (and the sizes match). Per-test values: a
// rasteriser-exact test can use {0.5, 0.0, 8}; noisy or driver-dependent ones looser.
struct GoldenTolerance {
    double max_rmse = 1.0;
    double max_share_over = 0.001;
    int threshold = 8;
};

// Compares `actual` with the PNG at `golden`. On success returns ok and writes nothing
// (it removes stale <name>.* outputs of an earlier failure, so approving never picks up
// an old render). On failure, or when the golden is missing/unreadable, creates out_dir
// and writes <name>.actual.png, plus <name>.diff.png and <name>.golden.png when a golden
// exists, where <name> is golden's stem; the error names the golden, the metrics, the
// tolerance and the files written.
Result<void> checkGolden(const Image8& actual, const std::filesystem::path& golden,
                         const std::filesystem::path& out_dir, const GoldenTolerance& tolerance);

}  // namespace lantern
