#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "image/ImageCompare.h"
#include "render/Ibl.h"

using lantern::EnvironmentMaps;
using lantern::SkyParams;

namespace {

constexpr double kPi = std::numbers::pi;

SkyParams constantSky(glm::vec3 radiance) {
    SkyParams sky;
    sky.zenith_color = sky.horizon_color = sky.ground_color = radiance;
    sky.sun_intensity = 0.0f;
    return sky;
}

// Directions spread over the sphere (Fibonacci lattice), deterministic.
std::vector<glm::vec3> sphereDirections(int count) {
    std::vector<glm::vec3> dirs;
    double golden_angle = kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < count; ++i) {
        double y = 1.0 - 2.0 * (i + 0.5) / count;
        double r = std::sqrt(1.0 - y * y);
        double phi = golden_angle * i;
        dirs.emplace_back(float(r * std::cos(phi)), float(y), float(r * std::sin(phi)));
    }
    return dirs;
}

// Solid-angle-weighted mean radiance of one equirect mip.
glm::dvec3 sphereMean(const std::vector<glm::vec4>& texels, uint32_t w, uint32_t h) {
    glm::dvec3 sum(0.0);
    double weight = 0.0;
    for (uint32_t y = 0; y < h; ++y) {
        double s = std::sin(kPi * (y + 0.5) / h);
        for (uint32_t x = 0; x < w; ++x) sum += glm::dvec3(texels[y * w + x]) * s;
        weight += s * w;
    }
    return sum / weight;
}

double cosineKernel(double t) {
    return std::max(t, 0.0) / kPi;
}

// max(t, 0) / pi truncated to SH bands 0..2 (Funk-Hecke): what 9 coefficients represent.
double bandLimitedKernel(double t) {
    return (1.0 + 2.0 * t + 1.25 * (1.5 * t * t - 0.5)) / (4.0 * kPi);
}

std::vector<glm::vec3> testNormals(const SkyParams& sky) {
    std::vector<glm::vec3> normals = sphereDirections(24);
    normals.push_back(glm::normalize(sky.sun_direction));
    normals.push_back({0, 1, 0});
    normals.push_back({0, -1, 0});
    return normals;
}

// Brute-force integral of L(w) kernel(n.w) dw on a fine grid of the analytic sky.
glm::dvec3 bruteIrradianceOverPi(const SkyParams& sky, glm::vec3 n, uint32_t width,
                                 double (*kernel)(double)) {
    uint32_t height = width / 2;
    glm::dvec3 sum(0.0);
    for (uint32_t y = 0; y < height; ++y) {
        float v = (y + 0.5f) / height;
        double solid_angle = std::sin(kPi * v) * (kPi / height) * (2.0 * kPi / width);
        for (uint32_t x = 0; x < width; ++x) {
            glm::vec3 dir = lantern::equirectDirection((x + 0.5f) / width, v);
            double weight = kernel(double(glm::dot(n, dir))) * solid_angle;
            if (weight != 0.0) sum += glm::dvec3(lantern::skyRadiance(sky, dir)) * weight;
        }
    }
    return sum;
}

uint8_t toDisplay(float linear) {
    float mapped = linear / (1.0f + linear);  // Reinhard: keeps the sun from clipping flat
    return uint8_t(std::lround(255.0f * std::pow(std::clamp(mapped, 0.0f, 1.0f), 1.0f / 2.2f)));
}

// All radiance mips stacked top to bottom, each scaled (nearest) to the base size.
lantern::Image8 mipMontage(const EnvironmentMaps& maps) {
    uint32_t w = maps.base_width;
    uint32_t h = maps.base_height;
    lantern::Image8 image = lantern::Image8::make(w, h * maps.mip_count);
    for (uint32_t mip = 0; mip < maps.mip_count; ++mip) {
        uint32_t mw = w >> mip;
        for (uint32_t y = 0; y < h; ++y) {
            for (uint32_t x = 0; x < w; ++x) {
                glm::vec4 c = maps.radiance_mips[mip][(y >> mip) * mw + (x >> mip)];
                uint8_t* p = &image.rgba[((mip * h + y) * size_t{w} + x) * 4];
                p[0] = toDisplay(c.r), p[1] = toDisplay(c.g), p[2] = toDisplay(c.b), p[3] = 255;
            }
        }
    }
    return image;
}

}  // namespace

TEST_CASE("Equirect uv and direction round trip and match the documented axes") {
    for (glm::vec3 dir : sphereDirections(200)) {
        glm::vec2 uv = lantern::equirectUv(dir);
        CHECK(uv.x >= 0.0f);
        CHECK(uv.x <= 1.0f);
        glm::vec3 back = lantern::equirectDirection(uv.x, uv.y);
        CHECK(glm::dot(back, dir) == doctest::Approx(1.0).epsilon(1e-5));
    }
    glm::vec2 forward = lantern::equirectUv({0, 0, -1});
    CHECK(forward.x == doctest::Approx(0.5));
    CHECK(forward.y == doctest::Approx(0.5));
    CHECK(lantern::equirectUv({1, 0, 0}).x == doctest::Approx(0.75));
    CHECK(lantern::equirectUv({-1, 0, 0}).x == doctest::Approx(0.25));
    CHECK(lantern::equirectUv({0, 1, 0}).y == doctest::Approx(0.0));
    CHECK(lantern::equirectUv({0, -1, 0}).y == doctest::Approx(1.0));
    glm::vec3 up = lantern::equirectDirection(0.3f, 0.0f);
    CHECK(up.y == doctest::Approx(1.0));
}

TEST_CASE("BRDF LUT is sane and matches known split-sum values") {
    EnvironmentMaps maps = lantern::buildEnvironment(SkyParams{}, 16, 2, 32);
    REQUIRE(maps.brdf_lut.size() == 32u * 32u);
    for (glm::vec2 ab : maps.brdf_lut) {
        CHECK(ab.x >= 0.0f);
        CHECK(ab.y >= 0.0f);
        CHECK(ab.x + ab.y <= 1.0f + 1e-3f);
    }
    glm::vec2 smooth_normal = lantern::integrateBrdf(1.0f, 0.0f);
    CHECK(smooth_normal.x == doctest::Approx(1.0).epsilon(0.01));
    CHECK(smooth_normal.y == doctest::Approx(0.0).epsilon(0.01));
    // Row 0 is smooth, last column faces the viewer: close to (1, 0) as well.
    glm::vec2 corner = maps.brdf_lut[31];
    CHECK(corner.x > 0.95f);
    CHECK(corner.y < 0.02f);
    // Reference values from an independent brute-force hemisphere quadrature of the same
    // integral (F = 1 split into (1 - Fc, Fc), Smith-Schlick k = alpha / 2), at texel
    // centres. Scale falls with roughness, bias matters only near grazing; this also
    // checks that the axes are not swapped.
    struct Reference {
        uint32_t x, y;
        float scale, bias;
    };
    for (Reference ref :
         {Reference{30, 30, 0.35910f, 0.00009f}, Reference{15, 15, 0.73147f, 0.02152f},
          Reference{10, 25, 0.56365f, 0.01245f}, Reference{30, 15, 0.89659f, 0.00010f}}) {
        glm::vec2 lut = maps.brdf_lut[ref.y * 32 + ref.x];
        CAPTURE(ref.x);
        CAPTURE(ref.y);
        CHECK(lut.x == doctest::Approx(ref.scale).epsilon(0.01));
        CHECK(lut.y == doctest::Approx(ref.bias).epsilon(0.05).scale(0.01));
    }
}

TEST_CASE("White furnace: constant sky gives constant irradiance and constant mips") {
    glm::vec3 radiance(0.8f, 1.5f, 0.3f);
    EnvironmentMaps maps = lantern::buildEnvironment(constantSky(radiance));
    for (glm::vec3 n : sphereDirections(64)) {
        glm::vec3 e = lantern::evalShIrradiance(maps.irradiance_sh, n);
        for (int c = 0; c < 3; ++c) CHECK(e[c] == doctest::Approx(radiance[c]).epsilon(0.02));
    }
    for (uint32_t mip = 0; mip < maps.mip_count; ++mip) {
        REQUIRE(maps.radiance_mips[mip].size() ==
                size_t{maps.base_width >> mip} * (maps.base_height >> mip));
        float worst = 0.0f;
        for (glm::vec4 t : maps.radiance_mips[mip]) {
            worst = std::max(worst, glm::length(glm::vec3(t) - radiance) / glm::length(radiance));
        }
        CHECK(worst < 1e-3f);
    }
}

TEST_CASE("SH irradiance of a sun-less sky matches a brute-force cosine integral") {
    SkyParams sky;
    sky.sun_intensity = 0.0f;
    EnvironmentMaps maps = lantern::buildEnvironment(sky);
    double worst_relative = 0.0;
    double worst_absolute = 0.0;
    double peak = 0.0;
    for (glm::vec3 n : testNormals(sky)) {
        glm::dvec3 brute = bruteIrradianceOverPi(sky, n, 512, cosineKernel);
        glm::dvec3 sh = glm::dvec3(lantern::evalShIrradiance(maps.irradiance_sh, n));
        worst_relative = std::max(worst_relative, glm::length(sh - brute) / glm::length(brute));
        worst_absolute = std::max(worst_absolute, glm::length(sh - brute));
        peak = std::max(peak, glm::length(brute));
    }
    MESSAGE("sun-less sky: SH vs cosine integral "
            << worst_absolute / peak * 100.0 << "% of peak, worst normal " << worst_relative * 100.0
            << "%");
    // The horizon is a near-step (bright band over dark ground), which 9 coefficients
    // smear; the worst normal is straight down, where irradiance is smallest.
    CHECK(worst_absolute / peak < 0.03);
    CHECK(worst_relative < 0.12);
}

TEST_CASE("SH irradiance of the sunny sky: exact for its band limit, close to the truth") {
    SkyParams sky;
    EnvironmentMaps maps = lantern::buildEnvironment(sky);
    double worst_band = 0.0;
    double worst_truth = 0.0;
    double peak = 0.0;
    for (glm::vec3 n : testNormals(sky)) {
        glm::dvec3 sh = glm::dvec3(lantern::evalShIrradiance(maps.irradiance_sh, n));
        glm::dvec3 band = bruteIrradianceOverPi(sky, n, 512, bandLimitedKernel);
        glm::dvec3 truth = bruteIrradianceOverPi(sky, n, 512, cosineKernel);
        worst_band = std::max(worst_band, glm::length(sh - band) / glm::length(band));
        worst_truth = std::max(worst_truth, glm::length(sh - truth));
        peak = std::max(peak, glm::length(truth));
    }
    MESSAGE("sunny sky: SH vs band-limited kernel "
            << worst_band * 100.0 << "%, vs cosine integral " << worst_truth / peak * 100.0
            << "% of peak");
    // Projection and evaluation are exact up to quadrature error...
    CHECK(worst_band < 0.005);
    // ...and 9 coefficients cannot do better than ~6% of a point light's peak (the
    // clamped cosine's order-2 truncation); the sun here is about half the irradiance.
    CHECK(worst_truth / peak < 0.05);
}

TEST_CASE("Prefiltered mips roughly conserve the sky's mean radiance") {
    EnvironmentMaps maps = lantern::buildEnvironment(SkyParams{});
    REQUIRE(maps.mip_count == 6);
    REQUIRE(maps.base_height == 64);
    glm::dvec3 base = sphereMean(maps.radiance_mips[0], maps.base_width, maps.base_height);
    for (uint32_t mip = 1; mip < maps.mip_count; ++mip) {
        glm::dvec3 mean =
            sphereMean(maps.radiance_mips[mip], maps.base_width >> mip, maps.base_height >> mip);
        for (int c = 0; c < 3; ++c) {
            CAPTURE(mip);
            CHECK(mean[c] == doctest::Approx(base[c]).epsilon(0.10));
        }
    }
}

TEST_CASE("Environment precompute time at default sizes") {
    auto start = std::chrono::steady_clock::now();
    EnvironmentMaps maps = lantern::buildEnvironment(SkyParams{});
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    MESSAGE("buildEnvironment(128, 6 mips, 32 LUT): " << ms << " ms");
    CHECK(maps.radiance_mips.size() == 6);
    // Loose on purpose: CI cores are shared; the budget (150 ms) is tracked by hand.
    CHECK(ms < 2000.0);
}

TEST_CASE("Radiance mips of the default sky match the golden") {
    EnvironmentMaps maps = lantern::buildEnvironment(SkyParams{});
    std::filesystem::path golden =
        std::filesystem::path(LANTERN_SOURCE_DIR) / "tests/golden/ibl_radiance_mips.png";
    std::filesystem::path out = std::filesystem::path(LANTERN_BINARY_DIR) / "test-output/golden";
    auto result = lantern::checkGolden(mipMontage(maps), golden, out, {1.0, 0.001, 8});
    CHECK_MESSAGE(result.ok(), (result.ok() ? std::string() : result.error()));
}
