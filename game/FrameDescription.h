// FrameDescription: everything the renderer needs to draw one frame of the game, as
// plain data with no renderer types, interpolated between the last two ticks.
// Contract: a value produced by Simulation::describe() on the simulation's thread and
// then owned by the caller (it may be moved to the render thread). Reusing one
// description across frames keeps its vectors' capacity: nothing is allocated once
// the player count is steady.
// Meshes are modelled in their own frame: Avatar stands on the origin facing -Z, 1.8 m
// tall; Firefly is a unit sphere (the transform scales it); Lantern hangs from its
// origin. The static arena (ArenaLayout / the scene's glTF) is not in here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "Entity.h"
#include "Input.h"

namespace lantern::game {

struct Instance {
    MeshKind mesh = MeshKind::Avatar;
    PlayerId owner = kNoPlayer;  // whose avatar/lantern; a first-person view hides its own
    glm::mat4 transform{1.0f};   // model to world
    glm::vec4 tint{1.0f};        // linear RGB multiplier (emissive for fireflies), alpha 1
    // Names the thing across frames (the renderer's motion history), never 0, unique in a
    // frame; it changes when the thing jumps (a round's respawn, a caught firefly), so a
    // teleport reads as "no history", not as a streak. Players: (id mod 2^28) << 3, the
    // round mod 4 << 1, 1 for the lantern; fireflies: bit 31, index mod 2^11 << 20, seed mod 2^20.
    uint32_t key = 0;
};

struct PointLight {
    glm::vec3 position{0.0f};
    glm::vec3 colour{1.0f};      // linear RGB, max component 1
    float intensity_cd = 0.0f;   // candela
    float range = 0.0f;          // metres, where the light may be cut off
    PlayerId owner = kNoPlayer;  // a player's lantern; kNoPlayer for fireflies
};

struct ViewCamera {
    PlayerId player = kNoPlayer;
    glm::vec3 eye{0.0f};
    glm::vec3 target{0.0f, 0.0f, -1.0f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float vertical_fov_degrees = 70.0f;
    bool first_person = false;
    uint32_t input_sequence = 0;  // the newest input of this player the frame contains
};

struct HudLine {
    PlayerId player = kNoPlayer;
    std::string text;  // e.g. "P1  12 pts   2:31"
    uint32_t score = 0;
    uint32_t seconds_left = 0;
    bool round_over = false;
};

struct FrameDescription {
    uint64_t tick = 0;   // the newer of the two ticks interpolated between
    float alpha = 0.0f;  // how far past `tick - 1` towards `tick` (1 = tick itself)
    uint32_t round = 0;
    std::vector<Instance> instances;  // avatars and lanterns first, then fireflies
    std::vector<PointLight> lights;   // lanterns first (they matter most), then fireflies
    std::vector<ViewCamera> cameras;  // one per player, in join order
    std::vector<HudLine> hud;         // one per player, same order as cameras
};

}  // namespace lantern::game
