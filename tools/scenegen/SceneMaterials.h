// SceneMaterials: the courtyard's textures and materials, added to a GltfWriter.
// Contract: called once per writer, single-threaded; the returned indices refer to
// that writer's materials[] and are valid for its lifetime.
#pragma once

#include <array>
#include <cstdint>

#include "GltfWriter.h"

namespace lantern::scenegen {

struct CourtyardMaterials {
    int paving = -1;       // all four maps, tiled
    int stone = -1;        // colour + normal
    int stone_baked = -1;  // as stone, plus occlusion read through TEXCOORD_1
    int wood = -1;
    int iron = -1;
    int glow = -1;           // emissive, KHR_materials_emissive_strength
    int leaves = -1;         // alpha MASK, double-sided
    int glass = -1;          // alpha BLEND, double-sided
    int vertex_colour = -1;  // white factor, so COLOR_0 shows as is
    // Index = metallic * kSphereRoughnessSteps + roughness step.
    static constexpr int kSphereRoughnessSteps = 5;
    std::array<int, 2 * kSphereRoughnessSteps> spheres{};
};

CourtyardMaterials addCourtyardMaterials(GltfWriter& writer, std::uint64_t seed);

}  // namespace lantern::scenegen
