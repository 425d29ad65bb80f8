// RestirErrorMap: where restir-di's per-frame relMSE against the reference lives (`lantern
// bench --tiers`, "restir" → "error_map"). Each pixel's share of relMSE (image/HdrImage.h's
// term (x - ref)² / (ref² + ε), summed over the channels) summed by class of pixel, the share
// of the worst pixels, and the reference's own noise (the judge's 64-spp reference against one
// of 16x the samples: an error no estimator can go under).
//
// The classes come from restir-di's brute force (every light at every pixel, a ray each;
// RestirBruteForce.comp) drawn four ways — all, unshadowed, point lights only, no light — so
// that a pixel's ReSTIR light, its visibility fraction and its emissive-triangle share are
// known: dark (ref² < ε: the epsilon dominates), no ReSTIR light, umbra, penumbra or fully lit
// (each of these two split by whether the point lights or the emissive triangles give most of
// it).
//
// Contract: render thread (the session's). The session's renderer must be a restir-di one
// with debug_hdr_readback, as TierBench's reference session is; toggles come back as they were.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/Result.h"
#include "image/HdrImage.h"
#include "session/ReferenceRender.h"
#include "session/RenderSession.h"

namespace lantern::app {

enum class PixelClass : uint8_t {
    Dark,              // ref² < ε in every channel: the epsilon, not the pixel, sets its weight
    NoRestirLight,     // ReSTIR's lights give it under 1 % of its reference (sky, ambient only)
    Umbra,             // its lights all blocked (visibility fraction < kUmbra)
    PenumbraPoints,    // partly blocked, most of its unshadowed light from point lights
    PenumbraEmissive,  // partly blocked, most from emissive triangles
    LitPoints,         // visibility fraction > kLit, mostly point lights
    LitEmissive,       // the same, mostly emissive triangles
    Count,
};
inline constexpr size_t kPixelClasses = size_t(PixelClass::Count);
const char* pixelClassName(PixelClass c);

// Visibility fractions (shadowed / unshadowed luminance of ReSTIR's light) that bound the
// penumbra: the brute force's triangle samples are jittered per frame, so "strictly between 0
// and 1" is taken with this margin.
inline constexpr double kUmbra = 0.02, kLit = 0.98;

struct PixelClasses {
    uint32_t width = 0, height = 0;
    std::vector<PixelClass> of;  // per pixel, rows top to bottom
    std::array<uint32_t, kPixelClasses> count{};
};

// The four brute-force images' light (exposed luminance) per pixel, for classify().
struct BruteLight {
    std::vector<double> shadowed, unshadowed, points;  // ReSTIR's light: all, no rays, points
};

// Classes from the brute-force light and the reference (exposed by `exposure`).
PixelClasses classify(const BruteLight& light, const ImageF& reference, double exposure);

// Draws the brute force four ways at the reference's camera and size and classes the pixels;
// `brute` gets the whole brute force (every light, shadowed).
Result<PixelClasses> classifyPixels(session::RenderSession& session,
                                    const session::ReferenceKey& key, const ImageF& reference,
                                    ImageF& brute);

// Per-pixel error of `image` against `reference` (relMse's terms summed over the channels,
// not yet divided by pixels × 3).
std::vector<double> pixelErrors(const ImageF& image, const ImageF& reference, double exposure);

// Over `frames` (each against `reference`): each class's share of the summed error and its own
// relMSE, the median share of each frame's worst 16 pixels and worst 1 %, and each frame's
// worst pixel (x, y, its class, its share of that frame's relMSE, its exposed luminance and
// the reference's).
nlohmann::json errorShares(const std::vector<ImageF>& frames, const ImageF& reference,
                           double exposure, const PixelClasses& classes);

// One restir-di setting's frames (a still camera, in order), by name ("restir", "ris", ...).
struct ModeFrames {
    std::string name;
    std::vector<ImageF> frames;
};

// The bench's "error_map": the classes (pixel counts) and the brute force's relMSE; per mode
// errorShares() over its last `judged` frames, each frame's worst pixel over all of them, and
// the median per-frame relMSE of the judged frames against a reference of kFineSpp times
// the samples ("relmse_vs_fine": the figure without most of the judge's own noise, a
// diagnostic — the bench's ratio stays against the judge); "reference_noise": the judge's
// relMSE against that fine one; "brute", "brute_vs_fine": the brute force's against each.
// The fine reference is cached as the judge is (its own key).
inline constexpr uint32_t kFineSpp = 16;
nlohmann::json restirErrorMap(session::RenderSession& session, const session::ReferenceKey& key,
                              const ImageF& reference, const std::vector<ModeFrames>& modes,
                              size_t judged);

}  // namespace lantern::app
