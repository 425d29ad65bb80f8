// The bench's restir-di error map (app/RestirErrorMap.h) on made-up images: pixels classed
// by the brute force's light (dark, no ReSTIR light, umbra, penumbra, fully lit; points or
// emissive), each class's share of the error, the worst pixels' share and where the worst is.
#include <doctest/doctest.h>

#include "app/RestirErrorMap.h"

using namespace lantern;

namespace {

ImageF grey(uint32_t w, uint32_t h, float v) {
    ImageF out = ImageF::make(w, h);
    for (float& c : out.rgb) c = v;
    return out;
}

}  // namespace

TEST_CASE("restir error map: classes from the brute force's light, shares of the error") {
    constexpr uint32_t kW = 4, kH = 2;
    ImageF ref = grey(kW, kH, 0.1f);
    ref.rgb[0] = ref.rgb[1] = ref.rgb[2] = 0.005f;  // pixel 0: darker than sqrt(epsilon)
    app::BruteLight light;
    // Pixels: 0 dark; 1 no ReSTIR light; 2 umbra; 3 penumbra (points); 4 penumbra (emissive);
    // 5 lit (points); 6 lit (emissive); 7 lit (points).
    light.unshadowed = {0.1, 0.0, 0.08, 0.08, 0.08, 0.08, 0.08, 0.08};
    light.shadowed = {0.1, 0.0, 0.0, 0.04, 0.04, 0.08, 0.08, 0.08};
    light.points = {0.1, 0.0, 0.0, 0.04, 0.01, 0.08, 0.0, 0.06};
    const app::PixelClasses c = app::classify(light, ref, 1.0);
    using app::PixelClass;
    const PixelClass want[kW * kH] = {
        PixelClass::Dark,           PixelClass::NoRestirLight,    PixelClass::Umbra,
        PixelClass::PenumbraPoints, PixelClass::PenumbraEmissive, PixelClass::LitPoints,
        PixelClass::LitEmissive,    PixelClass::LitPoints};
    for (size_t p = 0; p < kW * kH; ++p) CHECK(c.of[p] == want[p]);
    CHECK(c.count[size_t(PixelClass::LitPoints)] == 2);

    // Two frames: the first off by 10 % at pixel 5 only, the second by 10 % everywhere but
    // doubled at pixel 6 (its worst).
    ImageF a = ref, b = ref;
    for (size_t ch = 0; ch < 3; ++ch) a.rgb[5 * 3 + ch] *= 1.1f;
    for (float& v : b.rgb) v *= 1.1f;
    for (size_t ch = 0; ch < 3; ++ch) b.rgb[6 * 3 + ch] = ref.rgb[6 * 3 + ch] * 2.0f;
    const nlohmann::json s = app::errorShares({a, b}, ref, 1.0, c);
    double shares = 0.0;
    for (const auto& [name, k] : s["classes"].items()) shares += k["share"].get<double>();
    CHECK(shares == doctest::Approx(1.0));
    CHECK(s["classes"]["lit_emissive"]["share"].get<double>() > 0.5);
    CHECK(s["worst_pixel_per_frame"][0]["x"] == 1);  // pixel 5: (1, 1)
    CHECK(s["worst_pixel_per_frame"][0]["y"] == 1);
    CHECK(s["worst_pixel_per_frame"][0]["share"].get<double>() == doctest::Approx(1.0));
    CHECK(s["worst_pixel_per_frame"][1]["x"] == 2);  // pixel 6
    CHECK(s["worst_pixel_per_frame"][1]["class"] == "lit_emissive");
    CHECK(s["top16_share_median"].get<double>() == doctest::Approx(1.0));  // 8 pixels < 16
    // The mean over both frames and all pixels is relMse's own figure.
    const std::vector<double> ea = app::pixelErrors(a, ref, 1.0),
                              eb = app::pixelErrors(b, ref, 1.0);
    double sum = 0.0;
    for (size_t p = 0; p < ea.size(); ++p) sum += ea[p] + eb[p];
    const double mean = sum / (2.0 * 3.0 * kW * kH);
    CHECK(s["relmse"].get<double>() == doctest::Approx(mean));
    CHECK(relMse(b, ref).value() * 0.5 + relMse(a, ref).value() * 0.5 == doctest::Approx(mean));
}
