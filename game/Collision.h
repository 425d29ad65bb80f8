// CollisionWorld: the arena's solids, floor, pool and perimeter in the form the
// simulation queries: push a vertical capsule out of everything (players), cast a
// sphere along a segment (the follow camera), test overlap (tests, respawns).
// Contract: built once from an ArenaLayout and immutable afterwards; every query is
// const and allocation-free for the caller, so any number of threads may query one
// world at once. It copies what it needs and keeps no reference to the layout.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "ArenaLayout.h"

namespace lantern::game {

struct CapsuleMove {
    bool grounded = false;  // standing on the floor or on top of a solid
    bool in_water = false;  // feet below the pool's surface
    bool hit_wall = false;  // pushed sideways by a solid or the perimeter this step
};

class CollisionWorld {
public:
    explicit CollisionWorld(const ArenaLayout& layout);

    // Moves `feet` (the bottom of a vertical capsule of `radius` and `height`) out of
    // every solid, onto the floor or the pool's floor and inside the perimeter, and
    // removes the part of `velocity` that points into what it touched, so a player
    // slides along a wall instead of stopping dead.
    CapsuleMove resolveCapsule(glm::vec3& feet, glm::vec3& velocity, float radius,
                               float height) const;

    // The fraction in [0, 1] of the segment from->to that a sphere of `radius` can
    // travel before it touches a solid, the floor or the perimeter (1: nothing in the
    // way). A start that already touches gives 0.
    float castSphere(glm::vec3 from, glm::vec3 to, float radius) const;

    bool sphereOverlaps(glm::vec3 center, float radius) const;
    bool capsuleOverlaps(glm::vec3 feet, float radius, float height) const;

    float groundHeight(glm::vec2 xz) const;  // 0, or -pool_depth over the pool
    bool inPool(glm::vec2 xz) const;
    float halfSize() const { return m_half_size; }
    size_t solidCount() const { return m_solids.size(); }

    struct Solid {
        ShapeKind kind = ShapeKind::Box;
        glm::vec3 center{0.0f};
        glm::vec3 half{0.5f};  // cylinders: x = z = radius
        float cos_y = 1.0f;    // the box's rotation about +Y, kept as cos/sin
        float sin_y = 0.0f;
    };

private:
    // A uniform grid over the floor: each cell lists the solids whose footprint
    // touches it, so a query looks at a handful of solids even in a scaled arena.
    template <typename Visit>
    void forEachNear(glm::vec2 lo, glm::vec2 hi, Visit&& visit) const;
    glm::ivec2 cellOf(glm::vec2 xz) const;

    std::vector<Solid> m_solids;
    std::vector<uint32_t> m_cell_start;  // m_cells^2 + 1 offsets into m_cell_items
    std::vector<uint32_t> m_cell_items;
    std::vector<glm::ivec2> m_solid_first_cell;  // lets a query visit each solid once
    int32_t m_cells = 1;
    float m_cell_size = 4.0f;
    float m_half_size = 15.0f;
    glm::vec2 m_pool_center{0.0f};
    glm::vec2 m_pool_half{0.0f};
    float m_pool_depth = 0.0f;
};

}  // namespace lantern::game
