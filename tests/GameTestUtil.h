// Helpers shared by the game tests: a small hand-made arena whose every solid is at a
// known place (so collision tests do not depend on the generator), and a driver that
// feeds one player's inputs tick by tick.
#pragma once

#include <cmath>
#include <numbers>

#include "game/Simulation.h"

namespace lantern::game::test {

inline constexpr float kPi = std::numbers::pi_v<float>;

// The yaw that faces the direction (dx, dz): forward is (-sin yaw, 0, -cos yaw).
inline float yawFacing(float dx, float dz) {
    return std::atan2(-dx, -dz);
}

// 20 m square, walls' inner faces at +-9.5; a pillar, a square crate, a crate turned
// 45 degrees, a lintel high enough to walk under, and a pool.
inline ArenaLayout testLayout() {
    ArenaLayout a;
    a.half_size = 10.0f;
    a.wall_height = 3.0f;
    auto box = [&](const char* name, glm::vec3 c, glm::vec3 h, float rot = 0.0f) {
        a.solids.push_back({name, ShapeKind::Box, SurfaceKind::Stone, c, h, rot});
    };
    box("wall_n", {0, 1.5f, 9.75f}, {10, 1.5f, 0.25f});
    box("wall_s", {0, 1.5f, -9.75f}, {10, 1.5f, 0.25f});
    box("wall_e", {9.75f, 1.5f, 0}, {0.25f, 1.5f, 10});
    box("wall_w", {-9.75f, 1.5f, 0}, {0.25f, 1.5f, 10});
    a.solids.push_back(
        {"pillar", ShapeKind::Cylinder, SurfaceKind::Stone, {0, 1.5f, -5}, {0.5f, 1.5f, 0.5f}, 0});
    box("crate", {-5, 0.5f, -5}, {0.5f, 0.5f, 0.5f});
    box("crate_turned", {5, 0.5f, 5}, {0.5f, 0.5f, 0.5f}, kPi / 4.0f);
    box("lintel", {5, 3.0f, -5}, {1.0f, 0.25f, 1.0f});
    a.pool_center = {-5, 0, 5};
    a.pool_half_size = {2.0f, 1.5f};
    a.pool_depth = 0.6f;
    for (int i = 0; i < 8; ++i) {
        a.spawn_points.push_back(
            {-3.0f + 2.0f * static_cast<float>(i % 4), 0.0f, i < 4 ? -1.5f : 1.5f});
    }
    a.firefly_min = {-9, 0.3f, -9};
    a.firefly_max = {9, 3.0f, 9};
    return a;
}

inline GameConfig testConfig(uint32_t fireflies = 200) {
    GameConfig c;
    c.seed = 11;
    c.firefly_count = fireflies;
    return c;
}

// Feeds one player's input, numbering the samples itself.
struct Driver {
    Simulation& sim;
    PlayerId id;
    uint32_t sequence = 0;

    void submit(PlayerInput in) {
        in.sequence = ++sequence;
        (void)sim.submitInput(id, in);
    }
    void hold(PlayerInput in, int ticks) {
        for (int t = 0; t < ticks; ++t) {
            submit(in);
            sim.tick();
        }
    }
    const Player& player() const { return *sim.findPlayer(id); }
    glm::vec3 feet() const { return player().avatar.position; }
};

inline PlayerInput walk(float move_y, float move_x = 0.0f) {
    PlayerInput in;
    in.move_x = move_x;
    in.move_y = move_y;
    return in;
}

}  // namespace lantern::game::test
