// ArenaParts: the pieces buildArena() is made of, shared by Arena.cpp (layout
// solids, floor, pool) and ArenaDressing.cpp (lanterns, moon, ivy, material chart).
// Contract: internal to scenegen, single-threaded, called in a fixed order.
#pragma once

#include <string>

#include <glm/gtc/quaternion.hpp>

#include "Architecture.h"
#include "ArenaMaterials.h"
#include "GltfWriter.h"
#include "Random.h"
#include "game/ArenaLayout.h"

namespace lantern::scenegen {

struct ArenaContext {
    GltfWriter& writer;
    const game::ArenaLayout& layout;
    const ArenaMaterials& materials;
    Detail detail;
    // Node index of each layout solid, in layout order (dressing hangs on walls).
    std::vector<int> solid_nodes;
    // The glass lamp every lantern hangs (made on first use) and its height.
    int lamp_mesh = -1;
    float lamp_height = 0.0f;
};

inline glm::quat yaw(float radians) {
    return glm::angleAxis(radians, glm::vec3(0.0f, 1.0f, 0.0f));
}

inline int singleMesh(GltfWriter& writer, const std::string& name, const MeshData& mesh,
                      int material) {
    return writer.addMesh(name, {Primitive{writer.addGeometry(mesh), material}});
}

// Untextured materials read neither uvs nor tangents: leave them out of the file.
inline MeshData untextured(MeshData mesh) {
    mesh.uv0.clear();
    mesh.uv1.clear();
    mesh.tangents.clear();
    return mesh;
}

// Only baked surfaces read TEXCOORD_1.
inline MeshData withoutUv1(MeshData mesh) {
    mesh.uv1.clear();
    return mesh;
}

// A full-height perimeter wall (walls carry lanterns and ivy on their inner face).
bool isWall(const game::ArenaLayout& layout, const game::ArenaShape& shape);

void addSolids(ArenaContext& arena);
void addFloorAndPool(ArenaContext& arena);
void addLanternPosts(ArenaContext& arena, Rng& rng);
void addWallDressing(ArenaContext& arena, Rng& rng);
void addMaterialChart(ArenaContext& arena);
void addMoon(GltfWriter& writer);

}  // namespace lantern::scenegen
