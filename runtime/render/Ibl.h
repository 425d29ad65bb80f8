// Ibl: CPU precompute of image-based lighting (radiance mips, irradiance SH, BRDF LUT)
// from an analytic procedural sky.
// Contract: pure functions, no global state; everything is reentrant and single-threaded
// (call from any thread, e.g. a loading thread). EnvironmentMaps is a plain value that
// owns its texel arrays; the renderer uploads them and may then drop the value. Results
// are deterministic for a given compiler and flags (fixed Hammersley sets, no RNG).
//
// The conventions below are shared with the GLSL side; the shader must match exactly.
//
// World frame: right-handed, +Y up, -Z forward.
//
// Equirect mapping (all maps here: W x H texels, H = W / 2, row 0 is the top = up):
//   u = atan(dir.x, -dir.z) / (2*pi) + 0.5      // GLSL atan(y, x) is C's atan2(y, x)
//   v = acos(clamp(dir.y, -1, 1)) / pi          // v = 0 straight up, v = 1 straight down
//   inverse: phi = (u - 0.5) * 2*pi, theta = v * pi,
//            dir = (sin(theta) * sin(phi), cos(theta), -sin(theta) * cos(phi))
//   so u = 0.5 looks along -Z, u = 0.75 along +X, u = 0.25 along -X, u = 0 / 1 along +Z
//   (the wrap seam). Texel (x, y) holds the value at its centre ((x + .5) / W, (y + .5) / H).
//   Sampler: linear min/mag/mip, REPEAT in u, CLAMP_TO_EDGE in v. Always sample with
//   textureLod: implicit derivatives jump at the u seam and would pick the 1-texel mip.
//
// Roughness is perceptual (glTF roughnessFactor) r; GGX alpha = r * r;
//   D(n.h) = alpha^2 / (pi * ((n.h)^2 * (alpha^2 - 1) + 1)^2).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace lantern {

// Linear HDR radiance. Defaults: a clear late-afternoon sky, sun ~20 degrees up.
struct SkyParams {
    // Unit vector pointing from the scene TOWARD the sun (light travels along
    // -sun_direction). Normalised by skyRadiance, so a rough value is fine.
    glm::vec3 sun_direction{0.39900f, 0.34913f, -0.84788f};
    glm::vec3 sun_color{1.0f, 0.85f, 0.68f};
    // Irradiance the sun lobe delivers to a surface facing it, so an analytic
    // directional light of sun_color * sun_intensity * radiance_scale matches the sky's
    // sun. (A renderer adding that light as well as the IBL counts the sun twice.)
    float sun_intensity = 3.0f;
    // Angular standard deviation (radians) of the sun's Gaussian lobe. Kept >= ~1 texel of
    // the 128x64 base map (0.049 rad) so the disk does not alias; 0.06 = ~8 degrees FWHM.
    float sun_angular_size = 0.06f;
    glm::vec3 zenith_color{0.16f, 0.30f, 0.62f};
    glm::vec3 horizon_color{0.72f, 0.66f, 0.56f};
    glm::vec3 ground_color{0.11f, 0.10f, 0.09f};
    // Multiplies all radiance (no exposure is applied anywhere here).
    float radiance_scale = 1.0f;
};

// Radiance arriving from direction `dir` (unit, pointing away from the viewer into the
// sky): a zenith-horizon-ground gradient plus the sun lobe and a wide, faint glow
// (15% of sun_intensity again) around it; the sun fades out just below the horizon.
glm::vec3 skyRadiance(const SkyParams& sky, glm::vec3 dir);

glm::vec3 equirectDirection(float u, float v);
glm::vec2 equirectUv(glm::vec3 dir);

// Everything is linear, float, ready for R32G32B32A32_SFLOAT / R16G16B16A16_SFLOAT and
// R32G32_SFLOAT / R16G16_SFLOAT uploads (row 0 first, no padding).
struct EnvironmentMaps {
    // Radiance: mip i is (base_width >> i) x (base_height >> i), texel (x, y) at
    // radiance_mips[i][y * (base_width >> i) + x], rgb = radiance, a = 1. Mip i is the sky
    // prefiltered for roughness r_i = i / (mip_count - 1) (GGX, N = V = R), mip 0 = the sky
    // itself (box-filtered from a 2x source). Specular lookup:
    //   textureLod(radiance, equirectUv(R), r * (mip_count - 1))
    uint32_t base_width = 0;
    uint32_t base_height = 0;
    uint32_t mip_count = 0;
    std::vector<std::vector<glm::vec4>> radiance_mips;
    // Diffuse: 9 real SH coefficients (rgb in xyz, w = 0) of irradiance / pi, with the
    // cosine-lobe band factors (1, 2/3, 1/4) and the basis constants already folded in, so
    // the shader evaluates only polynomials (n = unit world normal):
    //   E(n)/pi = c0 + c1*n.y + c2*n.z + c3*n.x + c4*n.x*n.y + c5*n.y*n.z
    //           + c6*(3*n.z*n.z - 1) + c7*n.x*n.z + c8*(n.x*n.x - n.y*n.y)
    //   diffuse = albedo * max(E(n)/pi, 0)       (Lambert: albedo/pi * E)
    // i.e. c_i = (A_l / pi) * K_i * integral(L(w) * K_i * P_i(w) dw) for the standard
    // order (l,m) = 00, 1-1, 10, 11, 2-2, 2-1, 20, 21, 22 with K = 0.282095, 0.488603 (x3),
    // 1.092548, 1.092548, 0.315392, 1.092548, 0.546274 and A_l = pi, 2pi/3, pi/4.
    std::array<glm::vec4, 9> irradiance_sh{};
    // Split-sum BRDF (Karis 2013): brdf_lut[y * brdf_lut_size + x] = (scale, bias) at
    // NdotV = (x + .5) / size (columns) and roughness r = (y + .5) / size (rows, row 0 =
    // smooth). Smith-Schlick G with k = alpha / 2. Sample with a linear, clamp-to-edge
    // sampler at texture(lut, vec2(NdotV, r)); specular = prefiltered * (F0 * x + y).
    uint32_t brdf_lut_size = 0;
    std::vector<glm::vec2> brdf_lut;
};

// base_width must be a power of two >= 4 (base_height = base_width / 2); mip_count is
// clamped to [1, log2(base_height) + 1]. Defaults take ~45-65 ms on one core (budget 150 ms).
EnvironmentMaps buildEnvironment(const SkyParams& sky, uint32_t base_width = 128,
                                 uint32_t mip_count = 6, uint32_t lut_size = 32);

// Split-sum integral at one point (what a LUT texel holds), for checks off texel centres.
glm::vec2 integrateBrdf(float n_dot_v, float roughness, uint32_t sample_count = 1024);

// The GLSL formula above on the CPU, clamped at 0 like the shader should: E(n) / pi.
glm::vec3 evalShIrradiance(const std::array<glm::vec4, 9>& sh, glm::vec3 n);

}  // namespace lantern
