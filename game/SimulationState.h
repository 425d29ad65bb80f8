// SimulationState: all of the game's state as one plain value, so that snapshots,
// the state hash and restore cover exactly the same thing. Contract: owned by one
// Simulation and touched only on its thread; copying it copies the game. Fields
// derived from others (shapes, lights, the lanterns' poses, firefly positions) are
// recomputed after a restore rather than stored.
#pragma once

#include <cstdint>
#include <vector>

#include "Firefly.h"
#include "Input.h"
#include "Player.h"

namespace lantern::game {

struct GameConfig {
    uint64_t seed = 1;
    uint32_t arena_scale = 1;  // ArenaLayout scale (props multiplied)
    uint32_t firefly_count = 240;
    uint32_t round_ticks = 180 * 60;        // a 3-minute round at 60 Hz
    uint32_t intermission_ticks = 10 * 60;  // then a new round; 0: only startRound()
};

inline constexpr uint32_t kTickRate = 60;
inline constexpr float kTickSeconds = 1.0f / static_cast<float>(kTickRate);
inline constexpr uint32_t kMaxArenaScale = 256;
inline constexpr uint32_t kMaxFireflies = 4096;

struct RoundState {
    uint32_t number = 1;
    uint32_t ticks_left = 0;
    bool running = true;             // false: scores are frozen until the next round
    uint32_t intermission_left = 0;  // ticks until the next round starts by itself
};

struct SimulationState {
    GameConfig config;
    uint64_t tick = 0;       // ticks run so far
    uint64_t rng_state = 0;  // respawns draw from here
    PlayerId next_player_id = 1;
    RoundState round;
    std::vector<Player> players;  // ordered by id, which is join order
    std::vector<Firefly> fireflies;
};

}  // namespace lantern::game
