#include "ArenaLayout.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "Random.h"

namespace lantern::game {
namespace {

constexpr float kCellSize = 30.0f;
constexpr float kWallThickness = 0.5f;
constexpr float kDoorHalfWidth = 1.5f;
constexpr float kSpawnClearance = 0.7f;  // a player's radius and some elbow room
constexpr float kPi = std::numbers::pi_v<float>;

// Conservative circles keep props apart on the floor; exact shapes are not needed to
// decide that two props do not touch.
struct Footprint {
    glm::vec2 center;
    float radius;
};

class Placer {
public:
    bool isFree(glm::vec2 center, float radius) const {
        for (const Footprint& f : m_taken) {
            if (glm::length(center - f.center) < radius + f.radius) return false;
        }
        return true;
    }
    void take(glm::vec2 center, float radius) { m_taken.push_back({center, radius}); }

private:
    std::vector<Footprint> m_taken;
};

ArenaShape box(std::string name, SurfaceKind surface, glm::vec3 center, glm::vec3 half,
               float rotation_y = 0.0f) {
    return ArenaShape{std::move(name), ShapeKind::Box, surface, center, half, rotation_y};
}

// Four walls inside the floor square; the north and south walls have a doorway in the
// middle, so the courtyard reads as a place and the camera has somewhere to look out.
void addWalls(ArenaLayout& layout) {
    const float h = layout.half_size;
    const float t = kWallThickness * 0.5f;
    const float y = layout.wall_height * 0.5f;
    const float segment_half = (h - kDoorHalfWidth) * 0.5f;
    const float segment_x = kDoorHalfWidth + segment_half;
    for (float side : {-1.0f, 1.0f}) {
        const char* ns = side < 0 ? "south" : "north";
        for (float part : {-1.0f, 1.0f}) {
            std::string name = std::string("wall_") + ns + (part < 0 ? "_west" : "_east");
            layout.solids.push_back(box(name, SurfaceKind::Plaster,
                                        {part * segment_x, y, side * (h - t)},
                                        {segment_half, y, t}));
        }
        const char* ew = side < 0 ? "wall_west" : "wall_east";
        layout.solids.push_back(
            box(ew, SurfaceKind::Plaster, {side * (h - t), y, 0.0f}, {t, y, h - kWallThickness}));
    }
}

// Two piers and a lintel high enough to walk under.
void addArch(ArenaLayout& layout, Placer& placer) {
    const glm::vec3 c{0.0f, 0.0f, -9.0f};
    const glm::vec3 pier_half{0.4f, 1.6f, 0.4f};
    const glm::vec3 lintel_half{2.0f, 0.3f, 0.45f};
    for (float side : {-1.0f, 1.0f}) {
        layout.solids.push_back(box(side < 0 ? "arch_pier_west" : "arch_pier_east",
                                    SurfaceKind::Stone, c + glm::vec3(side * 1.6f, 1.6f, 0.0f),
                                    pier_half));
    }
    layout.solids.push_back(
        box("arch_lintel", SurfaceKind::Stone, c + glm::vec3(0.0f, 3.5f, 0.0f), lintel_half));
    placer.take({c.x, c.z}, glm::length(glm::vec2(lintel_half.x, lintel_half.z)));
}

void addPillars(ArenaLayout& layout, Placer& placer, Rng& rng, glm::vec2 cell, uint32_t index) {
    uint32_t n = 0;
    for (float z : {-6.0f, 6.0f}) {
        for (float x : {-7.5f, -2.5f, 2.5f, 7.5f}) {
            const float radius = rng.range(0.35f, 0.45f);
            const glm::vec2 p = cell + glm::vec2(x, z);
            if (!placer.isFree(p, radius)) continue;
            placer.take(p, radius);
            const float half_height = layout.wall_height * 0.45f;
            layout.solids.push_back(
                ArenaShape{"pillar_" + std::to_string(index) + "_" + std::to_string(n++),
                           ShapeKind::Cylinder,
                           SurfaceKind::Stone,
                           {p.x, half_height, p.y},
                           {radius, half_height, radius},
                           0.0f});
        }
    }
}

void addPosts(ArenaLayout& layout, Placer& placer, glm::vec2 cell) {
    for (int k = 0; k < 8; ++k) {
        LanternPost post;
        // Nudge round the ring until the pole is clear of whatever is already there.
        for (int attempt = 0; attempt < 16; ++attempt) {
            const float angle = (static_cast<float>(k) + 0.07f * attempt) * (kPi / 4.0f);
            const glm::vec2 p = cell + 12.0f * glm::vec2(std::cos(angle), std::sin(angle));
            if (!placer.isFree(p, post.radius + 0.3f)) continue;
            placer.take(p, post.radius + 0.3f);
            post.base = {p.x, 0.0f, p.y};
            layout.lantern_posts.push_back(post);
            break;
        }
    }
}

void addCrates(ArenaLayout& layout, Placer& placer, Rng& rng, glm::vec2 cell, uint32_t index) {
    for (int k = 0; k < 4; ++k) {
        for (int attempt = 0; attempt < 32; ++attempt) {
            const float half = rng.range(0.4f, 0.6f);
            const glm::vec2 p =
                cell + glm::vec2(rng.range(-12.0f, 12.0f), rng.range(-12.0f, 12.0f));
            const float yaw = rng.range(0.0f, kPi * 0.5f);
            if (!placer.isFree(p, half * std::numbers::sqrt2_v<float> + 0.9f)) continue;
            placer.take(p, half * std::numbers::sqrt2_v<float>);
            const std::string name = "crate_" + std::to_string(index) + "_" + std::to_string(k);
            layout.solids.push_back(
                box(name, SurfaceKind::Wood, {p.x, half, p.y}, glm::vec3(half), yaw));
            // The first crate of a cell gets a smaller one on top: something to jump onto.
            if (k == 0) {
                const float top = half * 0.7f;
                layout.solids.push_back(box(name + "_top", SurfaceKind::Wood,
                                            {p.x, 2.0f * half + top, p.y}, glm::vec3(top),
                                            yaw + 0.4f));
            }
            break;
        }
    }
}

void addSpawns(ArenaLayout& layout, Placer& placer, Rng& rng) {
    const float ring = 0.6f * layout.half_size;
    const float limit = layout.half_size - kWallThickness - kSpawnClearance;
    for (int k = 0; k < 8; ++k) {
        const float angle = (static_cast<float>(k) + 0.5f) * (kPi / 4.0f);
        glm::vec2 p = ring * glm::vec2(std::cos(angle), std::sin(angle));
        for (int attempt = 0; attempt < 256 && !placer.isFree(p, kSpawnClearance); ++attempt) {
            p = glm::clamp(p + glm::vec2(rng.range(-1.5f, 1.5f), rng.range(-1.5f, 1.5f)),
                           glm::vec2(-limit), glm::vec2(limit));
        }
        placer.take(p, kSpawnClearance);
        layout.spawn_points.push_back({p.x, 0.0f, p.y});
    }
}

// Cells nearest the centre are furnished first, so a scale that is not a square still
// gives a compact arena.
std::vector<glm::vec2> furnishedCells(uint32_t grid, uint32_t scale) {
    std::vector<glm::vec2> cells;
    const float origin = -0.5f * kCellSize * static_cast<float>(grid - 1);
    for (uint32_t j = 0; j < grid; ++j) {
        for (uint32_t i = 0; i < grid; ++i) {
            cells.push_back(glm::vec2(origin) + kCellSize * glm::vec2(i, j));
        }
    }
    std::stable_sort(cells.begin(), cells.end(),
                     [](glm::vec2 a, glm::vec2 b) { return glm::dot(a, a) < glm::dot(b, b); });
    cells.resize(std::min<size_t>(cells.size(), scale));
    return cells;
}

}  // namespace

ArenaLayout makeArenaLayout(uint64_t seed, uint32_t scale) {
    scale = std::max(scale, 1u);
    const auto grid = static_cast<uint32_t>(std::ceil(std::sqrt(static_cast<double>(scale))));
    ArenaLayout layout;
    layout.half_size = 0.5f * kCellSize * static_cast<float>(grid);
    layout.firefly_min = {-layout.half_size + 1.0f, 0.3f, -layout.half_size + 1.0f};
    layout.firefly_max = {layout.half_size - 1.0f, 3.5f, layout.half_size - 1.0f};
    Rng rng(seed);
    Placer placer;
    addWalls(layout);
    placer.take({layout.pool_center.x, layout.pool_center.z},
                glm::length(layout.pool_half_size) + 0.3f);
    addArch(layout, placer);
    const std::vector<glm::vec2> cells = furnishedCells(grid, scale);
    for (uint32_t i = 0; i < cells.size(); ++i) {
        Rng cell_rng = rng.fork(i);
        addPillars(layout, placer, cell_rng, cells[i], i);
        addPosts(layout, placer, cells[i]);
    }
    // Spawns before crates, so a crate never takes a spawn's place on free ground.
    Rng spawn_rng = rng.fork(0x5EA5);
    addSpawns(layout, placer, spawn_rng);
    for (uint32_t i = 0; i < cells.size(); ++i) {
        Rng crate_rng = rng.fork(0xC4A7E000u + i);
        addCrates(layout, placer, crate_rng, cells[i], i);
    }
    return layout;
}

}  // namespace lantern::game
