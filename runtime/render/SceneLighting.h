// SceneLighting: the lights a scene is drawn with, in the renderer's terms: the sun
// (from the scene's first directional light, else a default moonlit sky) and the
// point/spot lights sorted brightest first, the emissive triangles. Plain data, built once
// per scene.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "scene/SceneData.h"
#include "shared/Gpu.h"

namespace lantern::render {

struct SceneLighting {
    glm::vec3 sun_direction{0.35f, 0.8f, 0.45f};  // toward the sun, normalized
    glm::vec3 sun_radiance{3.0f, 2.9f, 2.7f};
    float ambient_scale = 1.0f;
    std::vector<gpu::LightGpu> lights;
    // The static scene's emitting triangles (EmissiveTriangles.h): restir-di's and the
    // reference's area lights; the raster tiers only see them as emissive surfaces.
    std::vector<gpu::EmissiveTriangleGpu> emissive_triangles;
};

SceneLighting lightingFor(const SceneData& scene);

// A point or spot light in the GPU's terms; range 0 picks one from the intensity.
gpu::LightGpu toGpuLight(const LightData& light);

}  // namespace lantern::render
