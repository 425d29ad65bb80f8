#include <doctest/doctest.h>

#include <cmath>

#include "game/ArenaLayout.h"

using namespace lantern::game;

namespace {

// Point against one solid, in the shape's own frame; `margin` grows the solid.
bool insideSolid(const ArenaShape& s, glm::vec3 p, float margin) {
    const glm::vec3 d = p - s.center;
    if (s.kind == ShapeKind::Cylinder) {
        return std::abs(d.y) <= s.half_extents.y + margin &&
               glm::length(glm::vec2(d.x, d.z)) <= s.half_extents.x + margin;
    }
    const float c = std::cos(s.rotation_y), sn = std::sin(s.rotation_y);
    const glm::vec3 local{c * d.x - sn * d.z, d.y, sn * d.x + c * d.z};
    return glm::all(glm::lessThanEqual(glm::abs(local), s.half_extents + glm::vec3(margin)));
}

bool sameLayout(const ArenaLayout& a, const ArenaLayout& b) {
    if (a.solids.size() != b.solids.size() || a.lantern_posts.size() != b.lantern_posts.size() ||
        a.spawn_points != b.spawn_points || a.half_size != b.half_size) {
        return false;
    }
    for (size_t i = 0; i < a.solids.size(); ++i) {
        const ArenaShape &x = a.solids[i], &y = b.solids[i];
        if (x.name != y.name || x.kind != y.kind || x.center != y.center ||
            x.half_extents != y.half_extents || x.rotation_y != y.rotation_y) {
            return false;
        }
    }
    for (size_t i = 0; i < a.lantern_posts.size(); ++i) {
        if (a.lantern_posts[i].base != b.lantern_posts[i].base) return false;
    }
    return true;
}

size_t countKind(const ArenaLayout& layout, ShapeKind kind, SurfaceKind surface) {
    size_t n = 0;
    for (const ArenaShape& s : layout.solids) n += (s.kind == kind && s.surface == surface);
    return n;
}

}  // namespace

TEST_CASE("GameArena: the same seed gives the same layout, another seed another") {
    const ArenaLayout a = makeArenaLayout(42), b = makeArenaLayout(42), c = makeArenaLayout(43);
    CHECK(sameLayout(a, b));
    CHECK_FALSE(sameLayout(a, c));
}

TEST_CASE("GameArena: the play arena has what the game needs") {
    const ArenaLayout layout = makeArenaLayout(7);
    CHECK(layout.half_size == doctest::Approx(15.0f));
    const size_t pillars = countKind(layout, ShapeKind::Cylinder, SurfaceKind::Stone);
    CHECK(pillars >= 6);
    CHECK(pillars <= 10);
    CHECK(countKind(layout, ShapeKind::Box, SurfaceKind::Wood) >= 3);
    CHECK(countKind(layout, ShapeKind::Box, SurfaceKind::Plaster) >= 4);  // walls
    CHECK(layout.lantern_posts.size() == 8);
    CHECK(layout.spawn_points.size() == 8);
}

TEST_CASE("GameArena: solids stay in the courtyard and off the pool, spawns are free") {
    for (uint32_t scale : {1u, 2u, 5u}) {
        for (uint64_t seed : {1ull, 2ull, 99ull}) {
            const ArenaLayout layout = makeArenaLayout(seed, scale);
            const float h = layout.half_size;
            for (const ArenaShape& s : layout.solids) {
                const float r = s.kind == ShapeKind::Cylinder
                                    ? s.half_extents.x
                                    : glm::length(glm::vec2(s.half_extents.x, s.half_extents.z));
                const bool walls = s.name.rfind("wall_", 0) == 0;
                if (!walls) {
                    CHECK(std::abs(s.center.x) + r <= h);
                    CHECK(std::abs(s.center.z) + r <= h);
                    // Not over the pool: the pool's rectangle against the shape's circle.
                    const glm::vec2 d =
                        glm::abs(glm::vec2(s.center.x, s.center.z) -
                                 glm::vec2(layout.pool_center.x, layout.pool_center.z));
                    CHECK(glm::length(glm::max(d - layout.pool_half_size, glm::vec2(0.0f))) > r);
                }
                CHECK(s.center.y - s.half_extents.y >= -1e-4f);
            }
            for (const glm::vec3& p : layout.spawn_points) {
                CHECK(std::abs(p.x) < h - 1.0f);
                CHECK(std::abs(p.z) < h - 1.0f);
                for (const ArenaShape& s : layout.solids) {
                    // The whole standing body, feet to head, with a player's radius.
                    for (float y : {0.1f, 0.9f, 1.7f}) {
                        CHECK_FALSE(insideSolid(s, p + glm::vec3(0, y, 0), 0.4f));
                    }
                }
            }
        }
    }
}

TEST_CASE("GameArena: scale multiplies the props roughly scale times") {
    const ArenaLayout one = makeArenaLayout(3, 1), four = makeArenaLayout(3, 4);
    const size_t pillars1 = countKind(one, ShapeKind::Cylinder, SurfaceKind::Stone);
    const size_t pillars4 = countKind(four, ShapeKind::Cylinder, SurfaceKind::Stone);
    CHECK(pillars4 >= 3 * pillars1);
    CHECK(four.lantern_posts.size() >= 3 * one.lantern_posts.size());
    CHECK(countKind(four, ShapeKind::Box, SurfaceKind::Wood) >=
          3 * countKind(one, ShapeKind::Box, SurfaceKind::Wood));
    CHECK(four.half_size == doctest::Approx(30.0f));
}
