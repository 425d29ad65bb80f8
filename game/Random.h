// Random: the game's only source of randomness, so a seed and an input log give the
// same state on every run. Contract: value type, no global state, not shared between
// threads. std:: distributions are not used on purpose: their algorithms are
// unspecified and differ between standard libraries.
#pragma once

#include <cstdint>

namespace lantern::game {

// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast, and its whole state is one word,
// which makes it trivial to snapshot.
class Rng {
public:
    explicit Rng(uint64_t seed = 0) : m_state(seed) {}

    uint64_t next() {
        m_state += 0x9E3779B97F4A7C15ull;
        uint64_t z = m_state;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }

    // [0, 1): the top 24 bits fit a float's mantissa exactly, so no rounding up to 1.
    float unit() { return static_cast<float>(next() >> 40) * (1.0f / 16777216.0f); }
    float range(float lo, float hi) { return lo + (hi - lo) * unit(); }
    uint32_t below(uint32_t n) { return n == 0 ? 0 : static_cast<uint32_t>(next() % n); }

    // A generator for one sub-task, so that adding draws in one place does not shift
    // every value drawn after it elsewhere.
    Rng fork(uint64_t salt) { return Rng(next() ^ (salt * 0xD1B54A32D192ED03ull)); }

    uint64_t state() const { return m_state; }
    void setState(uint64_t state) { m_state = state; }

private:
    uint64_t m_state;
};

// Stateless mix of two words, for per-entity streams that must not depend on the
// order entities are visited in.
inline uint64_t mixSeed(uint64_t a, uint64_t b) {
    Rng rng(a ^ (b * 0x9E3779B97F4A7C15ull));
    return rng.next();
}

}  // namespace lantern::game
