// Random: the generator's only source of randomness, and the reason its output is
// the same bytes on every machine. Contract: value types, no global state, not
// shared between threads. std:: distributions are not used on purpose: their
// algorithms are unspecified and differ between standard libraries.
#pragma once

#include <cstdint>

namespace lantern::scenegen {

// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast, and good enough for content.
class Rng {
public:
    explicit Rng(std::uint64_t seed) : m_state(seed) {}

    std::uint64_t next() {
        m_state += 0x9E3779B97F4A7C15ull;
        std::uint64_t z = m_state;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }

    // [0, 1): the top 24 bits fit a float's mantissa exactly, so no rounding up to 1.
    float unit() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }

    float range(float lo, float hi) { return lo + (hi - lo) * unit(); }

    // A generator for one sub-task, so that adding draws in one place does not
    // shift every value drawn after it elsewhere.
    Rng fork(std::uint64_t salt) { return Rng(next() ^ (salt * 0xD1B54A32D192ED03ull)); }

private:
    std::uint64_t m_state;
};

// Stateless lattice hash for value noise: the same (x, y, seed) always gives the
// same value in [0, 1), independent of evaluation order.
inline float hashUnit(std::int32_t x, std::int32_t y, std::uint64_t seed) {
    std::uint64_t h = seed ^ (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) ^
                      static_cast<std::uint32_t>(y);
    Rng rng(h);
    rng.next();
    return rng.unit();
}

}  // namespace lantern::scenegen
