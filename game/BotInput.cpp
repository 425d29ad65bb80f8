#include "BotInput.h"

#include <algorithm>
#include <cmath>

#include "Simulation.h"

namespace lantern::game {
namespace {

constexpr float kMaxTurnPerSample = 0.08f;
constexpr float kPi = 3.14159265358979f;

float wrapAngle(float a) {
    a = std::fmod(a + kPi, 2.0f * kPi);
    if (a < 0.0f) a += 2.0f * kPi;
    return a - kPi;
}

}  // namespace

BotSight sightFor(const Simulation& sim, PlayerId id) {
    BotSight sight;
    if (const Player* p = sim.findPlayer(id)) {
        sight.position = p->avatar.position;
        sight.yaw = p->avatar.yaw;
        sight.target = sim.nearestFirefly(p->avatar.position);
    }
    return sight;
}

BotInput::BotInput(uint64_t seed) : m_rng(mixSeed(seed, 0xB07)) {
    chooseMood();
}

void BotInput::chooseMood() {
    m_mood_ticks = 60 + m_rng.below(120);
    m_turn = m_rng.range(-0.04f, 0.04f);
    m_move_x = m_rng.range(-0.5f, 0.5f);
    m_move_y = m_rng.range(0.3f, 1.0f);
    m_boost = m_rng.unit() < 0.25f;
}

PlayerInput BotInput::next(const BotSight& sight) {
    PlayerInput in;
    in.sequence = ++m_sequence;
    if (m_mood_ticks == 0) chooseMood();
    --m_mood_ticks;
    in.move_x = m_move_x;
    in.move_y = m_move_y;
    in.boost = m_boost;
    in.look_x = m_turn;
    if (sight.target) {
        const glm::vec3 d = *sight.target - sight.position;
        // forward is (-sin yaw, -cos yaw), so this is the yaw that faces the target.
        const float want = std::atan2(-d.x, -d.z);
        const float turn = wrapAngle(want - sight.yaw);
        in.look_x = -std::clamp(turn, -kMaxTurnPerSample, kMaxTurnPerSample);
        in.move_x *= 0.3f;
        in.move_y = std::abs(turn) < 1.2f ? 1.0f : 0.2f;
    }
    // Nod slowly so views are not all at the horizon.
    m_pitch_phase += 0.02f;
    in.look_y = 0.004f * std::sin(m_pitch_phase);
    // Jumps are single presses: release after every press so each one counts.
    const bool want_jump = !m_jump_was_down && m_rng.unit() < 0.015f;
    in.jump = want_jump;
    m_jump_was_down = want_jump;
    in.interact = false;
    return in;
}

}  // namespace lantern::game
