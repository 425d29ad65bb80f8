// BotInput: a pretend player that produces PlayerInput samples deterministically from
// a seed: it wanders, looks around, sprints and jumps now and then, and, when it is
// shown a target, steers towards it (the runtime's --bot and the bench use it).
// Contract: value type, one per bot, used on the thread that feeds the simulation.
// The same seed and the same sights give the same samples on every run.
#pragma once

#include <cstdint>
#include <optional>

#include <glm/glm.hpp>

#include "Input.h"
#include "Random.h"

namespace lantern::game {

class Simulation;

// What the bot may know of the world; all optional, so it also runs blind (a thin peer
// that has only its own pictures).
struct BotSight {
    glm::vec3 position{0.0f};
    float yaw = 0.0f;
    std::optional<glm::vec3> target;
};

// The bot's own avatar and the nearest firefly, or a blind sight for an unknown id.
BotSight sightFor(const Simulation& sim, PlayerId id);

class BotInput {
public:
    explicit BotInput(uint64_t seed);

    // One sample per call; sequences start at 1 and grow by one.
    PlayerInput next(const BotSight& sight = {});
    uint32_t lastSequence() const { return m_sequence; }

private:
    void chooseMood();

    Rng m_rng;
    uint32_t m_sequence = 0;
    uint32_t m_mood_ticks = 0;
    float m_turn = 0.0f;  // radians per sample while wandering
    float m_move_x = 0.0f;
    float m_move_y = 1.0f;
    bool m_boost = false;
    float m_pitch_phase = 0.0f;
    bool m_jump_was_down = false;
};

}  // namespace lantern::game
