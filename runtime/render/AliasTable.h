// AliasTable: Vose's alias method over a frame's lights, so restir-di draws a light in O(1)
// with probability proportional to its power (shaders/RestirCommon.glsl samples it).
// Contract: pure functions, no Vulkan, any thread; buildAliasTable reuses `out` and its
// scratch vectors (once grown, nothing is allocated per frame).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "shared/Gpu.h"

namespace lantern::render {

// A light's weight in the table: luminance of its colour times its intensity (candela; a
// point light's power is 4 pi times that, a constant factor that cancels). 0 for black or
// non-positive lights, which are then never drawn.
float lightPower(const gpu::LightGpu& light);

// Fills `out` with one entry per weight (AliasEntryGpu: prob, alias, pdf = weight / total).
// Negative weights count as 0; with every weight 0 (or none) every entry gets pdf 0 and a
// sampler must not draw. Returns the total weight.
float buildAliasTable(std::span<const float> weights, std::vector<gpu::AliasEntryGpu>& out);

// Draws an index from `table` with two uniforms in [0, 1), as the shader does.
uint32_t sampleAliasTable(std::span<const gpu::AliasEntryGpu> table, float u_index, float u_keep);

}  // namespace lantern::render
