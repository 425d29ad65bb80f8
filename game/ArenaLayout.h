// ArenaLayout: the arena's solid shapes, pool, spawn points and firefly volume as
// plain data, made deterministically from a seed. Contract: value type, any thread.
// One layout serves both sides: the simulation collides against exactly these shapes
// and tools/scenegen writes its glTF geometry from them, so what a player sees is what
// stops them. Units are metres, +Y up, the courtyard centred on the origin.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace lantern::game {

enum class ShapeKind : uint32_t {
    Box = 0,       // axis-aligned after rotation_y: half_extents in local x/y/z
    Cylinder = 1,  // vertical: radius = half_extents.x, half height = half_extents.y
};

// What a shape looks like; scenegen picks the material, the game ignores it.
enum class SurfaceKind : uint32_t { Stone = 0, Wood = 1, Metal = 2, Plaster = 3 };

struct ArenaShape {
    std::string name;  // becomes the glTF node name
    ShapeKind kind = ShapeKind::Box;
    SurfaceKind surface = SurfaceKind::Stone;
    glm::vec3 center{0.0f};
    glm::vec3 half_extents{0.5f};
    float rotation_y = 0.0f;  // radians about +Y (boxes only)
};

struct LanternPost {
    glm::vec3 base{0.0f};  // on the ground
    float height = 2.2f;   // the lamp hangs here
    float radius = 0.08f;  // the pole; the simulation collides against it as a cylinder
};

struct ArenaLayout {
    float half_size = 15.0f;  // the courtyard floor spans [-half_size, half_size]^2
    float wall_height = 4.0f;
    std::vector<ArenaShape> solids;  // walls, pillars, arch pieces, crates, props
    glm::vec3 pool_center{0.0f};     // the pool is a sunken rectangle in the floor
    glm::vec2 pool_half_size{3.0f, 2.0f};
    float pool_depth = 0.6f;  // its floor sits this far below ground
    std::vector<LanternPost> lantern_posts;
    std::vector<glm::vec3> spawn_points;          // where players appear (on the ground)
    glm::vec3 firefly_min{-14.0f, 0.3f, -14.0f};  // fireflies drift inside this box
    glm::vec3 firefly_max{14.0f, 3.5f, 14.0f};
};

// scale >= 1 multiplies the props (crates, pillars rows, lantern posts) so the scene
// can be made heavy for benchmarks; scale 1 is the play arena. The courtyard is a grid
// of ceil(sqrt(scale))^2 cells of 30 m (half_size grows with it) and `scale` of them
// are furnished, so the density a player sees stays that of the play arena. There is
// one pool and one arch at any scale, and always 8 spawn points.
ArenaLayout makeArenaLayout(uint64_t seed, uint32_t scale = 1);

}  // namespace lantern::game
