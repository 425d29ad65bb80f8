// EmissiveTriangles: the static scene's emitting triangles as lights for restir-di and the
// reference (shaders/RestirCommon.glsl, shaders/Reference.comp): every triangle of every
// instance whose material emits (emissive factor x KHR_materials_emissive_strength > 0), in
// world space. An emissive texture is not sampled: the triangle emits the factor x strength
// over its whole area (the texture only modulates what the camera sees of the surface).
// Dynamic instances (fireflies' tinted glow) are not collected: they carry point lights.
// Contract: pure functions over SceneData, no Vulkan, any thread.
#pragma once

#include <vector>

#include "scene/SceneData.h"
#include "shared/Gpu.h"

namespace lantern::render {

// One entry per emitting triangle with non-zero area, front face = the glTF winding after
// the instance's transform (a mirroring transform swaps e1 and e2), two-sided where the
// material is double-sided; e1.w the power CDF (emissivePower, normalised; the last is 1).
std::vector<gpu::EmissiveTriangleGpu> collectEmissiveTriangles(const SceneData& scene);

// A triangle's weight in restir-di's alias table, in the point lights' unit (lightPower:
// luminance x candela = power / 4 pi): its power pi x area x luminance(radiance) (x 2
// two-sided), over 4 pi.
float emissivePower(const gpu::EmissiveTriangleGpu& triangle);

}  // namespace lantern::render
