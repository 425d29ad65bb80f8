#include "Arena.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "ArenaParts.h"

namespace lantern::scenegen {
namespace {

using game::ArenaShape;
using game::ShapeKind;
using game::SurfaceKind;

// Texture repeats per metre: the stone and plaster maps span 2 m, wood and metal 1 m
// (a crate face shows the planks once).
float uvScale(SurfaceKind surface) {
    return surface == SurfaceKind::Stone || surface == SurfaceKind::Plaster ? 0.5f : 1.0f;
}

int materialFor(const ArenaMaterials& m, const ArenaShape& shape) {
    switch (shape.surface) {
        // Blocks read their baked edge occlusion through TEXCOORD_1; columns have none.
        case SurfaceKind::Stone:
            return shape.kind == ShapeKind::Box ? m.stone_baked : m.stone;
        case SurfaceKind::Wood:
            return m.wood;
        case SurfaceKind::Metal:
            return m.metal;
        case SurfaceKind::Plaster:
            return m.plaster;
    }
    return m.stone;
}

// How far the lintel's underside is open between the arch's piers: from the
// lintel's centre to the nearest inner pier face. None when there is no arch.
std::optional<float> archOpening(const game::ArenaLayout& layout, const ArenaShape& lintel) {
    std::optional<float> opening;
    for (const ArenaShape& s : layout.solids) {
        if (s.name.rfind("arch_pier", 0) != 0) continue;
        const float inner = std::fabs(s.center.x - lintel.center.x) - s.half_extents.x;
        opening = std::min(opening.value_or(inner), inner);
    }
    if (opening && *opening > 0.2f && *opening < lintel.half_extents.x) return opening;
    return std::nullopt;
}

MeshData boxFor(const ArenaContext& arena, const ArenaShape& shape) {
    const float uv = uvScale(shape.surface);
    if (shape.name == "arch_lintel") {
        if (const std::optional<float> opening = archOpening(arena.layout, shape)) {
            // The crown stays a sixth of the lintel's height below its top.
            const float rise = shape.half_extents.y * (2.0f - 2.0f / 6.0f) - 0.05f;
            return makeArchedLintel(shape.half_extents, *opening, std::min(rise, *opening * 0.5f),
                                    arena.detail, uv);
        }
    }
    MeshData box = makeBox(shape.half_extents * 2.0f, uv);
    if (shape.surface == SurfaceKind::Plaster) {
        // Grime rising from the ground, multiplied into the plaster's colour.
        paintHeightGradient(box, glm::vec4(0.5f, 0.46f, 0.42f, 1.0f), glm::vec4(1.0f));
    }
    return box;
}

MeshData meshFor(const ArenaContext& arena, const ArenaShape& shape) {
    if (shape.kind == ShapeKind::Cylinder) {
        const float r = shape.half_extents.x, h = shape.half_extents.y;
        if (shape.surface == SurfaceKind::Stone) {
            return withoutUv1(makeColumn(r, h, arena.detail, uvScale(shape.surface)));
        }
        MeshData cylinder =
            makeCylinder(r, 2.0f * h, 24 * arena.detail.around, uvScale(shape.surface));
        return withoutUv1(translated(std::move(cylinder), glm::vec3(0.0f, -h, 0.0f)));
    }
    MeshData box = boxFor(arena, shape);
    return shape.surface == SurfaceKind::Stone ? box : withoutUv1(std::move(box));
}

// Stone coping along the top of a wall, a little wider than the wall, so the long
// plaster boxes end in a sill; above anyone's reach, so nothing collides with it.
void addCoping(ArenaContext& arena, const ArenaShape& wall, int wall_node) {
    const glm::vec3 size(2.0f * wall.half_extents.x + 0.1f, 0.12f,
                         2.0f * wall.half_extents.z + 0.1f);
    const MeshData coping = makeBox(size, uvScale(SurfaceKind::Stone));
    arena.writer.addNode({.name = wall.name + "_coping",
                          .translation = glm::vec3(0.0f, wall.half_extents.y + 0.06f, 0.0f),
                          .mesh = singleMesh(arena.writer, wall.name + "_coping", coping,
                                             arena.materials.stone_baked)},
                         wall_node);
}

}  // namespace

// Scale 8 has 64 columns; cut 3 x 2 finer than at scale 1 they carry it past a
// million triangles (about 1.6 M in all) while scale 1 stays near 55 k.
Detail detailForScale(std::uint32_t scale) {
    Detail detail;
    detail.around = 1 + static_cast<int>(scale) / 4;
    detail.along = 1 + static_cast<int>(scale) / 8;
    return detail;
}

bool isWall(const game::ArenaLayout& layout, const ArenaShape& shape) {
    return shape.kind == ShapeKind::Box && shape.name.rfind("wall_", 0) == 0 &&
           2.0f * shape.half_extents.y >= 0.9f * layout.wall_height;
}

void addSolids(ArenaContext& arena) {
    bool unindexed_done = false;
    for (const ArenaShape& shape : arena.layout.solids) {
        MeshData mesh = meshFor(arena, shape);
        // One crate goes without indices, for the renderer's non-indexed draw path.
        if (!unindexed_done && shape.surface == SurfaceKind::Wood && shape.kind == ShapeKind::Box) {
            mesh = deindex(mesh);
            unindexed_done = true;
        }
        const int node =
            arena.writer.addNode({.name = shape.name,
                                  .translation = shape.center,
                                  .rotation = yaw(shape.rotation_y),
                                  .mesh = singleMesh(arena.writer, shape.name, mesh,
                                                     materialFor(arena.materials, shape))});
        arena.solid_nodes.push_back(node);
        if (isWall(arena.layout, shape)) addCoping(arena, shape, node);
    }
}

void addFloorAndPool(ArenaContext& arena) {
    const game::ArenaLayout& layout = arena.layout;
    const float h = layout.half_size;
    const glm::vec2 pc(layout.pool_center.x, layout.pool_center.z);
    const glm::vec2 lo = pc - layout.pool_half_size, hi = pc + layout.pool_half_size;
    // Four paving strips around the pool's hole; uvs follow the world, so the slabs
    // run on across the seams. 256 px (4 x 4 slabs) per 2 m.
    const glm::vec2 strips[4][2] = {{{-h, -h}, {h, lo.y}},
                                    {{-h, hi.y}, {h, h}},
                                    {{-h, lo.y}, {lo.x, hi.y}},
                                    {{hi.x, lo.y}, {h, hi.y}}};
    MeshData ground;
    for (const auto& strip : strips) {
        const glm::vec2 size = strip[1] - strip[0];
        if (size.x <= 0.0f || size.y <= 0.0f) continue;
        const glm::ivec2 cells(std::max(1, static_cast<int>(std::ceil(size.x / 2.5f))),
                               std::max(1, static_cast<int>(std::ceil(size.y / 2.5f))));
        append(ground, makeFloorRect(strip[0], strip[1], cells, 0.5f));
    }
    arena.writer.addNode(
        {.name = "ground",
         .mesh = singleMesh(arena.writer, "ground", withoutUv1(ground), arena.materials.paving)});
    const MeshData basin = makeBasin(layout.pool_half_size, layout.pool_depth, 1.0f);
    const int pool =
        arena.writer.addNode({.name = "pool",
                              .translation = layout.pool_center,
                              .mesh = singleMesh(arena.writer, "pool_basin", withoutUv1(basin),
                                                 arena.materials.pool_tiles)});
    // The water lies 5 cm below the paving; finely cut so the renderer can move it.
    // Untextured: the renderer's waves work from world positions.
    const glm::vec2 water_size = layout.pool_half_size * 2.0f;
    const MeshData water = untextured(makePlane(water_size, 32, 1.0f));
    arena.writer.addNode({.name = "water",
                          .translation = glm::vec3(0.0f, -0.05f, 0.0f),
                          .mesh = singleMesh(arena.writer, "water", water, arena.materials.water)},
                         pool);
}

void buildArena(GltfWriter& writer, std::uint64_t seed, std::uint32_t scale) {
    const game::ArenaLayout layout = game::makeArenaLayout(seed, scale);
    Rng rng(seed);
    const ArenaMaterials materials = addArenaMaterials(writer, rng.next());
    ArenaContext arena{writer, layout, materials, detailForScale(scale), {}};
    // Each part draws from its own stream, so a change in one leaves the others be.
    Rng posts = rng.fork(1), walls = rng.fork(2);
    addFloorAndPool(arena);
    addSolids(arena);
    addLanternPosts(arena, posts);
    addWallDressing(arena, walls);
    addMaterialChart(arena);
    addMoon(writer);
    writer.setSceneExtras(Json{{"lantern_arena", Json{{"seed", seed}, {"scale", scale}}}});
}

}  // namespace lantern::scenegen
