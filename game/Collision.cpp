#include "Collision.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace lantern::game {
namespace {

constexpr float kGroundNormalY = 0.6f;  // steeper than ~53 degrees is a wall
constexpr float kPoolRimStep = 0.25f;   // below this under the rim, the pool walls hold
constexpr int kResolveIterations = 4;

struct Push {
    glm::vec3 normal;  // world space, out of the solid
    float depth;
};

using Solid = CollisionWorld::Solid;

glm::vec3 toLocal(const Solid& s, glm::vec3 world) {
    const glm::vec3 d = world - s.center;
    return {s.cos_y * d.x - s.sin_y * d.z, d.y, s.sin_y * d.x + s.cos_y * d.z};
}

glm::vec3 toWorldDir(const Solid& s, glm::vec3 local) {
    return {s.cos_y * local.x + s.sin_y * local.z, local.y, -s.sin_y * local.x + s.cos_y * local.z};
}

// The shape's closest point in the horizontal plane to local (x, z).
glm::vec2 closestXz(const Solid& s, glm::vec2 p) {
    if (s.kind == ShapeKind::Box)
        return glm::clamp(p, -glm::vec2(s.half.x, s.half.z), glm::vec2(s.half.x, s.half.z));
    const float len = glm::length(p);
    return len <= s.half.x ? p : p * (s.half.x / len);
}

// A capsule whose axis is already inside the solid: leave by the shortest way out.
Push deepPush(const Solid& s, glm::vec3 local, float a, float b, float r) {
    Push best{{0.0f, 1.0f, 0.0f}, s.half.y + r - a};
    const float down = b - (-s.half.y - r);
    if (down < best.depth) best = {{0.0f, -1.0f, 0.0f}, down};
    if (s.kind == ShapeKind::Box) {
        const float cand[4] = {s.half.x + r - local.x, s.half.x + r + local.x,
                               s.half.z + r - local.z, s.half.z + r + local.z};
        const glm::vec3 dirs[4] = {{1, 0, 0}, {-1, 0, 0}, {0, 0, 1}, {0, 0, -1}};
        for (int i = 0; i < 4; ++i) {
            if (cand[i] < best.depth) best = {dirs[i], cand[i]};
        }
    } else {
        const glm::vec2 d{local.x, local.z};
        const float len = glm::length(d);
        const glm::vec2 dir = len > 1e-6f ? d / len : glm::vec2(1.0f, 0.0f);
        const float out = s.half.x + r - len;
        if (out < best.depth) best = {{dir.x, 0.0f, dir.y}, out};
    }
    best.normal = toWorldDir(s, best.normal);
    return best;
}

// Vertical capsule (segment from feet.y + r to feet.y + height - r) against a solid.
std::optional<Push> pushCapsule(const Solid& s, glm::vec3 feet, float r, float height) {
    const glm::vec3 local = toLocal(s, feet);
    const float a = local.y + r;
    const float b = local.y + std::max(height - r, r);
    const glm::vec2 q = closestXz(s, {local.x, local.z});
    float seg_y = std::clamp(0.0f, a, b);
    float shape_y = seg_y;
    if (b < -s.half.y) {
        seg_y = b;
        shape_y = -s.half.y;
    } else if (a > s.half.y) {
        seg_y = a;
        shape_y = s.half.y;
    }
    const glm::vec3 diff{local.x - q.x, seg_y - shape_y, local.z - q.y};
    const float dist2 = glm::dot(diff, diff);
    if (dist2 >= r * r) return std::nullopt;
    if (dist2 < 1e-10f) return deepPush(s, local, a, b, r);
    const float dist = std::sqrt(dist2);
    return Push{toWorldDir(s, diff / dist), r - dist};
}

// Ray (local space) against an axis-aligned box: the entry t, or nullopt. t < 0 means
// the origin is inside.
std::optional<float> rayBox(glm::vec3 o, glm::vec3 d, glm::vec3 half) {
    float t0 = -std::numeric_limits<float>::infinity();
    float t1 = std::numeric_limits<float>::infinity();
    for (int i = 0; i < 3; ++i) {
        if (std::abs(d[i]) < 1e-9f) {
            if (std::abs(o[i]) > half[i]) return std::nullopt;
            continue;
        }
        float ta = (-half[i] - o[i]) / d[i], tb = (half[i] - o[i]) / d[i];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return std::nullopt;
    }
    if (t1 < 0.0f) return std::nullopt;
    return t0;
}

// Ray (local space) against a vertical cylinder of radius rr and half height hh.
std::optional<float> rayCylinder(glm::vec3 o, glm::vec3 d, float rr, float hh) {
    const glm::vec2 o2{o.x, o.z}, d2{d.x, d.z};
    if (glm::dot(o2, o2) <= rr * rr && std::abs(o.y) <= hh) return -1.0f;
    float best = std::numeric_limits<float>::infinity();
    const float qa = glm::dot(d2, d2);
    if (qa > 1e-12f) {
        const float qb = glm::dot(o2, d2), qc = glm::dot(o2, o2) - rr * rr;
        const float disc = qb * qb - qa * qc;
        if (disc >= 0.0f) {
            const float t = (-qb - std::sqrt(disc)) / qa;
            if (t >= 0.0f && std::abs(o.y + t * d.y) <= hh) best = t;
        }
    }
    if (std::abs(d.y) > 1e-9f) {
        for (float cap : {-hh, hh}) {
            const float t = (cap - o.y) / d.y;
            const glm::vec2 p = o2 + t * d2;
            if (t >= 0.0f && glm::dot(p, p) <= rr * rr) best = std::min(best, t);
        }
    }
    if (best == std::numeric_limits<float>::infinity()) return std::nullopt;
    return best;
}

Solid solidFrom(const ArenaShape& shape) {
    Solid s;
    s.kind = shape.kind;
    s.center = shape.center;
    s.half = shape.half_extents;
    if (shape.kind == ShapeKind::Cylinder) {
        s.half.z = s.half.x;
    } else {
        s.cos_y = std::cos(shape.rotation_y);
        s.sin_y = std::sin(shape.rotation_y);
    }
    return s;
}

// The solid's footprint on the floor as an axis-aligned rectangle (conservative).
void footprint(const Solid& s, glm::vec2& lo, glm::vec2& hi) {
    const float ex = std::abs(s.cos_y) * s.half.x + std::abs(s.sin_y) * s.half.z;
    const float ez = std::abs(s.sin_y) * s.half.x + std::abs(s.cos_y) * s.half.z;
    lo = glm::vec2(s.center.x - ex, s.center.z - ez);
    hi = glm::vec2(s.center.x + ex, s.center.z + ez);
}

}  // namespace

CollisionWorld::CollisionWorld(const ArenaLayout& layout)
    : m_half_size(layout.half_size),
      m_pool_center(layout.pool_center.x, layout.pool_center.z),
      m_pool_half(layout.pool_half_size),
      m_pool_depth(layout.pool_depth) {
    for (const ArenaShape& shape : layout.solids) m_solids.push_back(solidFrom(shape));
    for (const LanternPost& post : layout.lantern_posts) {
        const float half_height = 0.5f * (post.height + 0.3f);
        m_solids.push_back(
            solidFrom(ArenaShape{"", ShapeKind::Cylinder, SurfaceKind::Metal,
                                 post.base + glm::vec3(0.0f, half_height, 0.0f),
                                 glm::vec3(post.radius, half_height, post.radius), 0.0f}));
    }
    m_cells = std::max(1, static_cast<int32_t>(std::ceil(2.0f * m_half_size / m_cell_size)));
    // Counting sort into cells: two passes, no per-cell vectors.
    std::vector<uint32_t> counts(static_cast<size_t>(m_cells * m_cells) + 1, 0);
    auto for_cells = [&](const Solid& s, auto&& fn) {
        glm::vec2 lo, hi;
        footprint(s, lo, hi);
        const glm::ivec2 c0 = cellOf(lo), c1 = cellOf(hi);
        for (int z = c0.y; z <= c1.y; ++z) {
            for (int x = c0.x; x <= c1.x; ++x) fn(static_cast<size_t>(z * m_cells + x));
        }
        return c0;
    };
    for (const Solid& s : m_solids) for_cells(s, [&](size_t c) { ++counts[c + 1]; });
    for (size_t i = 1; i < counts.size(); ++i) counts[i] += counts[i - 1];
    m_cell_start = counts;
    m_cell_items.resize(counts.back());
    for (uint32_t i = 0; i < m_solids.size(); ++i) {
        m_solid_first_cell.push_back(
            for_cells(m_solids[i], [&](size_t c) { m_cell_items[counts[c]++] = i; }));
    }
}

glm::ivec2 CollisionWorld::cellOf(glm::vec2 xz) const {
    // Clamped while still float: converting a float beyond int's range (a body far
    // outside the arena) is undefined behaviour (found by fuzzing snapshots).
    const glm::vec2 f = glm::floor((xz + glm::vec2(m_half_size)) / m_cell_size);
    return glm::ivec2(glm::clamp(f, glm::vec2(0.0f), glm::vec2(float(m_cells - 1))));
}

template <typename Visit>
void CollisionWorld::forEachNear(glm::vec2 lo, glm::vec2 hi, Visit&& visit) const {
    const glm::ivec2 c0 = cellOf(lo), c1 = cellOf(hi);
    for (int z = c0.y; z <= c1.y; ++z) {
        for (int x = c0.x; x <= c1.x; ++x) {
            const size_t cell = static_cast<size_t>(z * m_cells + x);
            for (uint32_t k = m_cell_start[cell]; k < m_cell_start[cell + 1]; ++k) {
                const uint32_t i = m_cell_items[k];
                // A solid spanning several cells is visited only in the first cell that
                // both it and the query cover.
                const glm::ivec2 first = glm::max(m_solid_first_cell[i], c0);
                if (first.x == x && first.y == z) visit(m_solids[i]);
            }
        }
    }
}

bool CollisionWorld::inPool(glm::vec2 xz) const {
    const glm::vec2 d = glm::abs(xz - m_pool_center);
    return d.x < m_pool_half.x && d.y < m_pool_half.y;
}

float CollisionWorld::groundHeight(glm::vec2 xz) const {
    return inPool(xz) ? -m_pool_depth : 0.0f;
}

CapsuleMove CollisionWorld::resolveCapsule(glm::vec3& feet, glm::vec3& velocity, float radius,
                                           float height) const {
    CapsuleMove move;
    auto absorb = [&](glm::vec3 normal, float depth) {
        feet += normal * depth;
        const float into = glm::dot(velocity, normal);
        if (into < 0.0f) velocity -= into * normal;
        if (normal.y > kGroundNormalY) move.grounded = true;
        if (std::abs(normal.y) < kGroundNormalY) move.hit_wall = true;
    };
    const glm::vec2 reach(radius + 0.5f);
    for (int it = 0; it < kResolveIterations; ++it) {
        bool pushed = false;
        const glm::vec2 xz{feet.x, feet.z};
        forEachNear(xz - reach, xz + reach, [&](const Solid& s) {
            if (auto push = pushCapsule(s, feet, radius, height)) {
                absorb(push->normal, push->depth);
                pushed = true;
            }
        });
        if (!pushed) break;
    }
    // Deep in the pool, its walls hold the body inside the rectangle until a jump
    // lifts the feet near the rim.
    if (feet.y < -kPoolRimStep && inPool({feet.x, feet.z})) {
        const glm::vec2 limit = glm::max(m_pool_half - glm::vec2(radius), glm::vec2(0.0f));
        const glm::vec2 rel = glm::vec2(feet.x, feet.z) - m_pool_center;
        const glm::vec2 held = glm::clamp(rel, -limit, limit);
        if (held != rel) {
            if (held.x != rel.x) velocity.x = 0.0f;
            if (held.y != rel.y) velocity.z = 0.0f;
            feet.x = m_pool_center.x + held.x;
            feet.z = m_pool_center.y + held.y;
            move.hit_wall = true;
        }
    }
    const float ground = groundHeight({feet.x, feet.z});
    if (feet.y <= ground) {
        feet.y = ground;
        velocity.y = std::max(velocity.y, 0.0f);
        move.grounded = true;
    }
    const float limit = m_half_size - radius;
    const glm::vec2 inside =
        glm::clamp(glm::vec2(feet.x, feet.z), glm::vec2(-limit), glm::vec2(limit));
    if (inside.x != feet.x) velocity.x = 0.0f, move.hit_wall = true;
    if (inside.y != feet.z) velocity.z = 0.0f, move.hit_wall = true;
    feet.x = inside.x;
    feet.z = inside.y;
    move.in_water = inPool({feet.x, feet.z}) && feet.y < -0.05f;
    return move;
}

float CollisionWorld::castSphere(glm::vec3 from, glm::vec3 to, float radius) const {
    float best = 1.0f;
    const glm::vec3 d = to - from;
    const glm::vec2 lo = glm::min(glm::vec2(from.x, from.z), glm::vec2(to.x, to.z));
    const glm::vec2 hi = glm::max(glm::vec2(from.x, from.z), glm::vec2(to.x, to.z));
    // Solids grown by the radius: square corners where a true sweep is rounded, which
    // only keeps the camera a little further out of corners.
    forEachNear(lo - glm::vec2(radius), hi + glm::vec2(radius), [&](const Solid& s) {
        const glm::vec3 o = toLocal(s, from);
        const glm::vec3 dl{s.cos_y * d.x - s.sin_y * d.z, d.y, s.sin_y * d.x + s.cos_y * d.z};
        const std::optional<float> t =
            s.kind == ShapeKind::Box ? rayBox(o, dl, s.half + glm::vec3(radius))
                                     : rayCylinder(o, dl, s.half.x + radius, s.half.y + radius);
        if (t) best = std::min(best, std::max(*t, 0.0f));
    });
    // The perimeter holds the camera as it holds the players, doorways or not.
    const float limit = m_half_size - radius;
    for (int axis : {0, 2}) {
        if (std::abs(from[axis]) >= limit) return 0.0f;
        if (std::abs(to[axis]) > limit) {
            const float edge = to[axis] > 0.0f ? limit : -limit;
            best = std::min(best, (edge - from[axis]) / (to[axis] - from[axis]));
        }
    }
    const float floor_y = std::min(groundHeight({from.x, from.z}), groundHeight({to.x, to.z}));
    const float plane = floor_y + radius;
    if (from.y <= plane) return 0.0f;
    if (to.y < plane) best = std::min(best, (from.y - plane) / (from.y - to.y));
    return best;
}

bool CollisionWorld::capsuleOverlaps(glm::vec3 feet, float radius, float height) const {
    bool hit = false;
    const glm::vec2 xz{feet.x, feet.z};
    forEachNear(xz - glm::vec2(radius), xz + glm::vec2(radius), [&](const Solid& s) {
        if (!hit && pushCapsule(s, feet, radius, height)) hit = true;
    });
    return hit;
}

bool CollisionWorld::sphereOverlaps(glm::vec3 center, float radius) const {
    return capsuleOverlaps(center - glm::vec3(0.0f, radius, 0.0f), radius, 2.0f * radius);
}

}  // namespace lantern::game
