// GameBench: how fast the simulation steps, for `lantern bench --game`. Contract: a
// free function that builds its own Simulation with bots and reads the steady clock
// (the only place in game/ that does); run it on any one thread.
#pragma once

#include <cstdint>

namespace lantern::game {

struct GameBenchResult {
    uint32_t players = 0;
    uint32_t fireflies = 0;
    uint32_t ticks = 0;
    double tick_seconds_total = 0.0;  // wall time spent in tick() and input submission
    double ticks_per_second = 0.0;
    double describes_per_second = 0.0;  // describe() into a reused FrameDescription
    uint64_t final_hash = 0;
    uint32_t total_score = 0;
};

GameBenchResult measureTicksPerSecond(uint32_t players, uint32_t ticks, uint32_t fireflies = 240,
                                      uint32_t arena_scale = 1);

}  // namespace lantern::game
