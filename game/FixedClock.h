// FixedClock: turns measured real time into a whole number of fixed simulation ticks
// and the interpolation factor between the last two. Contract: value type, owned by
// whoever drives the simulation (the host's main thread); it never reads a clock
// itself, so tests and replays drive it with any time they like.
#pragma once

#include <cstdint>

namespace lantern::game {

class FixedClock {
public:
    static constexpr double kDefaultTickSeconds = 1.0 / 60.0;

    // max_ticks_per_advance bounds the catch-up after a stall: running every missed
    // tick would make the next frame slower still (the spiral of death), so the excess
    // time is dropped and counted instead.
    explicit FixedClock(double tick_seconds = kDefaultTickSeconds,
                        uint32_t max_ticks_per_advance = 8);

    // Adds real_seconds (negative or NaN counts as zero) and returns how many ticks to
    // run now.
    uint32_t advance(double real_seconds);

    // Fraction of a tick accumulated beyond the last tick, in [0, 1).
    float alpha() const;

    double tickSeconds() const { return m_tick_seconds; }
    uint64_t totalTicks() const { return m_total_ticks; }
    double droppedSeconds() const { return m_dropped_seconds; }

private:
    double m_tick_seconds;
    uint32_t m_max_ticks;
    double m_accumulator = 0.0;
    uint64_t m_total_ticks = 0;
    double m_dropped_seconds = 0.0;
};

}  // namespace lantern::game
