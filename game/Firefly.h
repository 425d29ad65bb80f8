// Firefly: one small emissive orb drifting through the arena's firefly box. Contract:
// plain data owned by the Simulation's state. Its path is a pure function of
// (anchor, seed, tick), so a snapshot stores only those and the drift is identical on
// every peer that restores it; the motion terms are derived from the seed on demand.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "Entity.h"

namespace lantern::game {

struct Firefly {
    Entity body;                  // sphere; position follows the path below
    glm::vec3 anchor{0.0f};       // the centre the firefly wanders around
    uint32_t seed = 0;            // picks its frequencies and phases
    bool just_respawned = false;  // this tick: no interpolation from the old place
};

// Sums of incommensurate sines: smooth, never periodic to the eye, and cheap.
struct FireflyPath {
    glm::vec3 freq_a, freq_b, phase_a, phase_b;
    float pulse_freq, pulse_phase;
};

inline constexpr float kFireflyRadius = 0.12f;
inline constexpr float kFireflyWander = 2.0f;  // metres each way horizontally

FireflyPath fireflyPath(uint32_t seed);
// Position at `tick`, kept inside [box_min, box_max].
glm::vec3 fireflyPosition(const Firefly& fly, const FireflyPath& path, uint64_t tick,
                          glm::vec3 box_min, glm::vec3 box_max);
// Glow in [0, 1] at `tick`: fireflies blink slowly.
float fireflyGlow(const FireflyPath& path, uint64_t tick);

}  // namespace lantern::game
