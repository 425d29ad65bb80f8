// ArenaMaterials: the arena's samplers, textures and materials, added to a
// GltfWriter, and the lantern materials that the props file shares with it.
// Contract: called once per writer, single-threaded; the returned indices refer to
// that writer's materials[] and are valid for its lifetime. Material names are
// part of the contract with the renderer ("water", "lantern_glass", "lantern_glow").
#pragma once

#include <array>
#include <cstdint>

#include "GltfWriter.h"

namespace lantern::scenegen {

struct LanternMaterials {
    int iron = -1;   // factors only: dark, fairly rough metal
    int glass = -1;  // KHR_materials_transmission, alpha BLEND as the fallback
    int glow = -1;   // emissive core, KHR_materials_emissive_strength
};

struct ArenaMaterials {
    int paving = -1;       // all four maps, tiled
    int stone = -1;        // colour + normal
    int stone_baked = -1;  // as stone, plus occlusion read through TEXCOORD_1
    int wood = -1;
    int plaster = -1;  // colour + normal; meshes add COLOR_0 grime (multiplied in)
    int metal = -1;    // hammered steel: metallic 1 to rusted 0 in its map
    int pool_tiles = -1;
    int water = -1;   // alpha BLEND, extras.lantern_water: the renderer animates it
    int leaves = -1;  // alpha MASK, double-sided
    LanternMaterials lantern;
    // Index = metallic * kSphereRoughnessSteps + roughness step.
    static constexpr int kSphereRoughnessSteps = 5;
    std::array<int, 2 * kSphereRoughnessSteps> spheres{};
};

LanternMaterials addLanternMaterials(GltfWriter& writer);

ArenaMaterials addArenaMaterials(GltfWriter& writer, std::uint64_t seed);

}  // namespace lantern::scenegen
