#include "Firefly.h"

#include <cmath>
#include <numbers>

#include "Random.h"

namespace lantern::game {
namespace {

constexpr double kTickSeconds = 1.0 / 60.0;
constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;

// sin(2 pi (f t + p)) with the phase reduced in double, so the path stays smooth in a
// session of days, when t * f no longer fits a float's precision.
float wave(float freq, float phase, uint64_t tick) {
    const double turns = static_cast<double>(freq) * static_cast<double>(tick) * kTickSeconds +
                         static_cast<double>(phase);
    const double frac = turns - std::floor(turns);
    return std::sin(kTwoPi * static_cast<float>(frac));
}

}  // namespace

FireflyPath fireflyPath(uint32_t seed) {
    Rng rng(mixSeed(seed, 0xF1F1));
    FireflyPath p;
    for (int i = 0; i < 3; ++i) {
        p.freq_a[i] = rng.range(0.05f, 0.11f);
        p.freq_b[i] = rng.range(0.13f, 0.29f);
        p.phase_a[i] = rng.unit();
        p.phase_b[i] = rng.unit();
    }
    p.pulse_freq = rng.range(0.2f, 0.6f);
    p.pulse_phase = rng.unit();
    return p;
}

glm::vec3 fireflyPosition(const Firefly& fly, const FireflyPath& path, uint64_t tick,
                          glm::vec3 box_min, glm::vec3 box_max) {
    const glm::vec3 amplitude{kFireflyWander, 0.5f, kFireflyWander};
    glm::vec3 offset;
    for (int i = 0; i < 3; ++i) {
        offset[i] = amplitude[i] * (0.65f * wave(path.freq_a[i], path.phase_a[i], tick) +
                                    0.35f * wave(path.freq_b[i], path.phase_b[i], tick));
    }
    return glm::clamp(fly.anchor + offset, box_min, box_max);
}

float fireflyGlow(const FireflyPath& path, uint64_t tick) {
    return 0.5f + 0.5f * wave(path.pulse_freq, path.pulse_phase, tick);
}

}  // namespace lantern::game
