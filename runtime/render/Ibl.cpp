#include "render/Ibl.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <numbers>

namespace lantern {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr double kPiD = std::numbers::pi;
// The glow makes the sun read as a bright sky region in the rough mips instead of a
// point; its share is extra energy on top of sun_intensity, not part of it.
constexpr float kSunGlowShare = 0.15f;
constexpr float kSunGlowSize = 0.35f;
// With filtered importance sampling 128 taps leave no visible noise down to r = 0.2;
// most of the cost is the 64x32 mip, so doubling this roughly doubles the prefilter.
constexpr uint32_t kPrefilterSamples = 128;
constexpr uint32_t kBrdfSamples = 512;

// One level of an equirect map on the CPU (rgb only; alpha is added on output).
struct EquirectLevel {
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<glm::vec3> texels;

    const glm::vec3& at(uint32_t x, uint32_t y) const { return texels[size_t{y} * width + x]; }
};
using EquirectChain = std::vector<EquirectLevel>;

// A GGX-sampled reflection direction in the lobe's frame (z = N = V = R).
struct LobeSample {
    glm::vec3 l;
    float n_dot_l;
    float lod;
};

float radicalInverse(uint32_t bits) {
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return float(bits) * 2.3283064365386963e-10f;
}

// GGX half vector around +z for Hammersley point i of n.
glm::vec3 sampleGgxHalfVector(uint32_t i, uint32_t n, float alpha) {
    float phi = 2.0f * kPi * float(i) / float(n);
    float xi = radicalInverse(i);
    float cos_theta = std::sqrt((1.0f - xi) / (1.0f + (alpha * alpha - 1.0f) * xi));
    float sin_theta = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
    return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

float ggxD(float n_dot_h, float alpha) {
    float a2 = alpha * alpha;
    float denom = n_dot_h * n_dot_h * (a2 - 1.0f) + 1.0f;
    return a2 / (kPi * denom * denom);
}

float smithSchlickG1(float n_dot_x, float k) {
    return n_dot_x / (n_dot_x * (1.0f - k) + k);
}

// Gaussian-in-angle lobe exp((cos - 1) / s), s = sigma^2, normalised so that its
// cosine-weighted integral about its own axis is 1 (int = 2 pi s (1 - s) to first order).
float sunLobe(float cos_angle, float sigma) {
    float s = sigma * sigma;
    return std::exp((cos_angle - 1.0f) / s) / (2.0f * kPi * s * (1.0f - s));
}

EquirectLevel renderSky(const SkyParams& sky, uint32_t width) {
    EquirectLevel level{width, width / 2, {}};
    level.texels.resize(size_t{level.width} * level.height);
    for (uint32_t y = 0; y < level.height; ++y) {
        float v = (float(y) + 0.5f) / float(level.height);
        for (uint32_t x = 0; x < level.width; ++x) {
            float u = (float(x) + 0.5f) / float(level.width);
            level.texels[size_t{y} * level.width + x] = skyRadiance(sky, equirectDirection(u, v));
        }
    }
    return level;
}

// 2x2 box weighted by texel solid angle (proportional to sin(theta) of the row), so
// each coarser texel is the mean radiance over its footprint.
EquirectLevel downsample(const EquirectLevel& src) {
    EquirectLevel dst{src.width / 2, src.height / 2, {}};
    dst.texels.resize(size_t{dst.width} * dst.height);
    for (uint32_t y = 0; y < dst.height; ++y) {
        float w0 = std::sin(kPi * (float(2 * y) + 0.5f) / float(src.height));
        float w1 = std::sin(kPi * (float(2 * y) + 1.5f) / float(src.height));
        float norm = 1.0f / (2.0f * (w0 + w1));
        for (uint32_t x = 0; x < dst.width; ++x) {
            glm::vec3 top = src.at(2 * x, 2 * y) + src.at(2 * x + 1, 2 * y);
            glm::vec3 bottom = src.at(2 * x, 2 * y + 1) + src.at(2 * x + 1, 2 * y + 1);
            dst.texels[size_t{y} * dst.width + x] = (top * w0 + bottom * w1) * norm;
        }
    }
    return dst;
}

EquirectChain buildSourceChain(const SkyParams& sky, uint32_t width) {
    EquirectChain chain;
    chain.push_back(renderSky(sky, width));
    while (chain.back().height > 1) chain.push_back(downsample(chain.back()));
    return chain;
}

// Bilinear with the GPU sampler's addressing: repeat in u, clamp to edge in v.
glm::vec3 sampleBilinear(const EquirectLevel& level, glm::vec2 uv) {
    float fx = uv.x * float(level.width) - 0.5f;
    float fy = uv.y * float(level.height) - 0.5f;
    float x_floor = std::floor(fx);
    float y_floor = std::floor(fy);
    float tx = fx - x_floor;
    float ty = fy - y_floor;
    int w = int(level.width);
    int h = int(level.height);
    int x0 = ((int(x_floor) % w) + w) % w;
    int x1 = (x0 + 1) % w;
    auto y0 = uint32_t(std::clamp(int(y_floor), 0, h - 1));
    auto y1 = uint32_t(std::clamp(int(y_floor) + 1, 0, h - 1));
    glm::vec3 top = glm::mix(level.at(uint32_t(x0), y0), level.at(uint32_t(x1), y0), tx);
    glm::vec3 bottom = glm::mix(level.at(uint32_t(x0), y1), level.at(uint32_t(x1), y1), tx);
    return glm::mix(top, bottom, ty);
}

glm::vec3 sampleTrilinear(const EquirectChain& chain, glm::vec3 dir, float lod) {
    lod = std::clamp(lod, 0.0f, float(chain.size() - 1));
    auto level = uint32_t(lod);
    float t = lod - float(level);
    glm::vec2 uv = equirectUv(dir);
    glm::vec3 fine = sampleBilinear(chain[level], uv);
    if (t <= 0.0f || level + 1 >= chain.size()) return fine;
    return glm::mix(fine, sampleBilinear(chain[level + 1], uv), t);
}

// The sample set is the same for every texel under N = V = R, so it is built once per
// mip. Each tap reads the source at the mip whose texels match the tap's solid angle
// (filtered importance sampling, GPU Gems 3 ch. 20), which removes the sun's aliasing.
std::vector<LobeSample> makeLobeSamples(float roughness, const EquirectLevel& source) {
    float alpha = std::max(roughness * roughness, 1e-4f);
    float texel_solid_angle = 4.0f * kPi / float(source.width * source.height);
    std::vector<LobeSample> samples;
    samples.reserve(kPrefilterSamples);
    for (uint32_t i = 0; i < kPrefilterSamples; ++i) {
        glm::vec3 h = sampleGgxHalfVector(i, kPrefilterSamples, alpha);
        glm::vec3 l = 2.0f * h.z * h - glm::vec3(0.0f, 0.0f, 1.0f);
        if (l.z <= 0.0f) continue;
        // pdf(l) = D * n.h / (4 v.h), and n.h == v.h when N = V.
        float pdf = ggxD(h.z, alpha) * 0.25f;
        float sample_solid_angle = 1.0f / (float(kPrefilterSamples) * pdf);
        float lod = 0.5f * std::log2(sample_solid_angle / texel_solid_angle) + 1.0f;
        samples.push_back({l, l.z, std::max(lod, 0.0f)});
    }
    return samples;
}

std::vector<glm::vec4> prefilterMip(const EquirectChain& chain, uint32_t width, uint32_t height,
                                    float roughness) {
    std::vector<LobeSample> samples = makeLobeSamples(roughness, chain[0]);
    std::vector<glm::vec4> texels(size_t{width} * height);
    for (uint32_t y = 0; y < height; ++y) {
        for (uint32_t x = 0; x < width; ++x) {
            glm::vec3 n = equirectDirection((float(x) + 0.5f) / float(width),
                                            (float(y) + 0.5f) / float(height));
            // Y-up frame: its only switch is inside the top/bottom texel rows, not across
            // the horizon in view.
            glm::vec3 up = std::abs(n.y) < 0.999f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
            glm::vec3 t = glm::normalize(glm::cross(up, n));
            glm::vec3 b = glm::cross(n, t);
            glm::vec3 sum(0.0f);
            float weight = 0.0f;
            for (const LobeSample& s : samples) {
                glm::vec3 l = t * s.l.x + b * s.l.y + n * s.l.z;
                sum += sampleTrilinear(chain, l, s.lod) * s.n_dot_l;
                weight += s.n_dot_l;
            }
            texels[size_t{y} * width + x] = glm::vec4(sum / weight, 1.0f);
        }
    }
    return texels;
}

std::vector<std::vector<glm::vec4>> buildRadianceMips(const EquirectChain& chain,
                                                      uint32_t base_width, uint32_t mip_count) {
    std::vector<std::vector<glm::vec4>> mips;
    // Mip 0 is the sky itself, box-filtered from the 2x source so the sun is antialiased.
    const EquirectLevel& base = chain[1];
    std::vector<glm::vec4> mip0;
    mip0.reserve(base.texels.size());
    for (const glm::vec3& texel : base.texels) mip0.emplace_back(texel, 1.0f);
    mips.push_back(std::move(mip0));
    for (uint32_t i = 1; i < mip_count; ++i) {
        float roughness = float(i) / float(mip_count - 1);
        mips.push_back(prefilterMip(chain, base_width >> i, (base_width / 2) >> i, roughness));
    }
    return mips;
}

// Basis constants K_i of the real SH basis Y_i = K_i * P_i, order as in Ibl.h.
const std::array<double, 9>& shConstants() {
    static const std::array<double, 9> k = [] {
        double k0 = 0.5 / std::sqrt(kPiD);
        double k1 = std::sqrt(3.0 / (4.0 * kPiD));
        double k2 = std::sqrt(15.0 / (4.0 * kPiD));
        double k20 = std::sqrt(5.0 / (16.0 * kPiD));
        double k22 = std::sqrt(15.0 / (16.0 * kPiD));
        return std::array<double, 9>{k0, k1, k1, k1, k2, k2, k20, k2, k22};
    }();
    return k;
}

std::array<double, 9> shPolynomials(glm::dvec3 n) {
    return {1.0,
            n.y,
            n.z,
            n.x,
            n.x * n.y,
            n.y * n.z,
            3.0 * n.z * n.z - 1.0,
            n.x * n.z,
            n.x * n.x - n.y * n.y};
}

// Midpoint-rule integral over the source texels (solid angle sin(theta) dtheta dphi),
// then the cosine-lobe convolution A_l / pi and the basis constant folded in.
std::array<glm::vec4, 9> projectIrradianceSh(const EquirectLevel& source) {
    std::array<glm::dvec3, 9> sums{};
    double d_phi = 2.0 * kPiD / double(source.width);
    double d_theta = kPiD / double(source.height);
    for (uint32_t y = 0; y < source.height; ++y) {
        double theta = (double(y) + 0.5) * d_theta;
        double solid_angle = std::sin(theta) * d_theta * d_phi;
        for (uint32_t x = 0; x < source.width; ++x) {
            double phi = ((double(x) + 0.5) / double(source.width) - 0.5) * 2.0 * kPiD;
            glm::dvec3 dir(std::sin(theta) * std::sin(phi), std::cos(theta),
                           -std::sin(theta) * std::cos(phi));
            glm::dvec3 radiance = glm::dvec3(source.at(x, y)) * solid_angle;
            std::array<double, 9> p = shPolynomials(dir);
            for (size_t i = 0; i < 9; ++i) sums[i] += radiance * p[i];
        }
    }
    constexpr std::array<double, 9> kBandOverPi = {1.0,  2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25,
                                                   0.25, 0.25,      0.25,      0.25};
    std::array<glm::vec4, 9> sh{};
    for (size_t i = 0; i < 9; ++i) {
        double k = shConstants()[i];
        sh[i] = glm::vec4(glm::vec3(sums[i] * (kBandOverPi[i] * k * k)), 0.0f);
    }
    return sh;
}

std::vector<glm::vec2> buildBrdfLut(uint32_t size) {
    std::vector<glm::vec2> lut(size_t{size} * size);
    for (uint32_t y = 0; y < size; ++y) {
        float roughness = (float(y) + 0.5f) / float(size);
        for (uint32_t x = 0; x < size; ++x) {
            float n_dot_v = (float(x) + 0.5f) / float(size);
            lut[size_t{y} * size + x] = integrateBrdf(n_dot_v, roughness, kBrdfSamples);
        }
    }
    return lut;
}

}  // namespace

glm::vec3 skyRadiance(const SkyParams& sky, glm::vec3 dir) {
    float y = std::clamp(dir.y, -1.0f, 1.0f);
    glm::vec3 radiance;
    if (y >= 0.0f) {
        // 1 - (1 - y)^3: a bright band near the horizon that settles to zenith colour.
        float a = 1.0f - y;
        radiance = glm::mix(sky.horizon_color, sky.zenith_color, 1.0f - a * a * a);
    } else {
        // The ground darkens within ~15 degrees below the horizon.
        float a = 1.0f + y;
        float a2 = a * a;
        float a8 = a2 * a2 * a2 * a2;
        radiance = glm::mix(sky.horizon_color, sky.ground_color, 1.0f - a8);
    }
    glm::vec3 sun = glm::normalize(sky.sun_direction);
    float cos_angle = glm::dot(dir, sun);
    float size = std::max(sky.sun_angular_size, 1e-3f);
    float lobe = sunLobe(cos_angle, size) + kSunGlowShare * sunLobe(cos_angle, kSunGlowSize);
    // The ground hides the sun: a glow leaking below the horizon would light floors from
    // underneath through the SH.
    float t = std::clamp((y + 0.05f) / 0.05f, 0.0f, 1.0f);
    float above_ground = t * t * (3.0f - 2.0f * t);
    radiance += sky.sun_color * (sky.sun_intensity * lobe * above_ground);
    return radiance * sky.radiance_scale;
}

glm::vec3 equirectDirection(float u, float v) {
    float phi = (u - 0.5f) * 2.0f * kPi;
    float theta = v * kPi;
    float sin_theta = std::sin(theta);
    return {sin_theta * std::sin(phi), std::cos(theta), -sin_theta * std::cos(phi)};
}

glm::vec2 equirectUv(glm::vec3 dir) {
    float u = std::atan2(dir.x, -dir.z) / (2.0f * kPi) + 0.5f;
    float v = std::acos(std::clamp(dir.y, -1.0f, 1.0f)) / kPi;
    return {u, v};
}

glm::vec2 integrateBrdf(float n_dot_v, float roughness, uint32_t sample_count) {
    n_dot_v = std::clamp(n_dot_v, 1e-4f, 1.0f);
    glm::vec3 v(std::sqrt(1.0f - n_dot_v * n_dot_v), 0.0f, n_dot_v);
    float alpha = roughness * roughness;
    float k = alpha * 0.5f;
    float scale = 0.0f;
    float bias = 0.0f;
    for (uint32_t i = 0; i < sample_count; ++i) {
        glm::vec3 h = sampleGgxHalfVector(i, sample_count, alpha);
        float v_dot_h = glm::dot(v, h);
        glm::vec3 l = 2.0f * v_dot_h * h - v;
        if (l.z <= 0.0f) continue;
        v_dot_h = std::max(v_dot_h, 0.0f);
        float g = smithSchlickG1(n_dot_v, k) * smithSchlickG1(l.z, k);
        float g_vis = g * v_dot_h / (h.z * n_dot_v);
        float fc = std::pow(1.0f - v_dot_h, 5.0f);
        scale += (1.0f - fc) * g_vis;
        bias += fc * g_vis;
    }
    return glm::vec2(scale, bias) / float(sample_count);
}

glm::vec3 evalShIrradiance(const std::array<glm::vec4, 9>& sh, glm::vec3 n) {
    glm::vec3 e = glm::vec3(sh[0]) + glm::vec3(sh[1]) * n.y + glm::vec3(sh[2]) * n.z +
                  glm::vec3(sh[3]) * n.x + glm::vec3(sh[4]) * (n.x * n.y) +
                  glm::vec3(sh[5]) * (n.y * n.z) + glm::vec3(sh[6]) * (3.0f * n.z * n.z - 1.0f) +
                  glm::vec3(sh[7]) * (n.x * n.z) + glm::vec3(sh[8]) * (n.x * n.x - n.y * n.y);
    return glm::max(e, glm::vec3(0.0f));
}

EnvironmentMaps buildEnvironment(const SkyParams& sky, uint32_t base_width, uint32_t mip_count,
                                 uint32_t lut_size) {
    assert(std::has_single_bit(base_width) && base_width >= 4);
    // Release builds round instead of indexing out of range.
    base_width = std::bit_floor(std::max(base_width, 4u));
    EnvironmentMaps maps;
    maps.base_width = base_width;
    maps.base_height = base_width / 2;
    maps.mip_count = std::clamp(mip_count, 1u, uint32_t(std::bit_width(maps.base_height)));
    EquirectChain chain = buildSourceChain(sky, 2 * base_width);
    maps.radiance_mips = buildRadianceMips(chain, base_width, maps.mip_count);
    maps.irradiance_sh = projectIrradianceSh(chain[0]);
    maps.brdf_lut_size = lut_size;
    maps.brdf_lut = buildBrdfLut(lut_size);
    return maps;
}

}  // namespace lantern
