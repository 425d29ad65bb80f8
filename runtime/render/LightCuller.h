// Tiled light culling on the CPU (forward+): for one view, which point/spot lights
// touch each LANTERN_TILE_SIZE-pixel tile. Contract: pure function, render thread;
// writes into a mapped per-frame buffer the caller owns. Lights that overflow a tile
// are the least important there (sorted by intensity first), so a crowded tile loses
// the faint ones.
#pragma once

#include <cstdint>
#include <vector>

#include "shared/Gpu.h"

namespace lantern::render {

uint32_t tilesAcross(uint32_t width);
uint32_t tilesDown(uint32_t height);
uint32_t tileWords(uint32_t width, uint32_t height);  // uints the view's grid takes

// `lights` must be sorted by importance (brightest first). `out` receives
// tileWords(width, height) uints.
void cullLights(const std::vector<gpu::LightGpu>& lights, const glm::mat4& view,
                const glm::mat4& proj, uint32_t width, uint32_t height, uint32_t* out);

}  // namespace lantern::render
