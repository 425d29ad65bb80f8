// Textures: procedural, tileable material maps as 8-bit pixel arrays.
// Contract: pure functions of (seed, size) returning values; no state, safe from
// any thread. Colour maps hold sRGB-encoded values; every other map is linear
// data in glTF's channel layout (metallicRoughness: G = roughness, B = metal;
// occlusion: R; normal: tangent space, +Y toward the top of the image).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lantern::scenegen {

struct Image {
    std::string name;  // file stem; written as name + ".png"
    int width = 0;
    int height = 0;
    int channels = 0;                  // 3 = RGB, 4 = RGBA
    std::vector<std::uint8_t> pixels;  // row-major, top row first
};

// The maps one textured material may use; an empty Image (width 0) = not made.
struct MaterialMaps {
    Image base_color;
    Image metal_rough;
    Image normal;
    Image occlusion;
};

// Square paving slabs with grout, for the ground: all four maps.
MaterialMaps makePavingTiles(std::uint64_t seed, int size);

// Rough-hewn blocks in running bond, for walls and pillars: colour and normal.
MaterialMaps makeStoneBlocks(std::uint64_t seed, int size);

// Vertical planks with grain, for crates and posts: colour, metal-rough, normal.
MaterialMaps makeWoodPlanks(std::uint64_t seed, int size);

// Lime plaster with trowel swirls and spalled patches: colour and normal.
MaterialMaps makePlaster(std::uint64_t seed, int size);

// Hammered steel with rust patches (rough dielectric where rusted): colour,
// metal-rough spanning metallic 0..1, normal.
MaterialMaps makeHammeredMetal(std::uint64_t seed, int size);

// Glazed square pool tiles (8 per side) with grout: colour, metal-rough, normal.
MaterialMaps makePoolTiles(std::uint64_t seed, int size);

// A diagonal lattice overgrown with leaves; alpha is 0 or 255 for alpha MASK.
Image makeLeafLattice(std::uint64_t seed, int size);

// Occlusion that darkens towards every edge of a 0..1 uv layout (read via TEXCOORD_1).
Image makeEdgeOcclusion(std::uint64_t seed, int size);

}  // namespace lantern::scenegen
