#include "render/SceneLighting.h"

#include <algorithm>
#include <cmath>

#include "render/EmissiveTriangles.h"

namespace lantern::render {

namespace {

// A light's reach when glTF gives no range: where its inverse-square falloff
// drops below 1/200 of a unit of irradiance, clamped to the scales scenes use.
float defaultRange(const LightData& light) {
    const float peak = light.intensity * std::max({light.color.r, light.color.g, light.color.b});
    return std::clamp(std::sqrt(std::max(peak, 0.0f) * 200.0f), 0.5f, 60.0f);
}

}  // namespace

gpu::LightGpu toGpuLight(const LightData& light) {
    gpu::LightGpu g{};
    const float range = light.range > 0.0f ? light.range : defaultRange(light);
    g.position_range = glm::vec4(light.position, range);
    g.color_intensity = glm::vec4(light.color, light.intensity);
    const bool spot = light.type == LightType::Spot;
    g.direction_type = glm::vec4(glm::normalize(light.direction),
                                 float(spot ? LANTERN_LIGHT_SPOT : LANTERN_LIGHT_POINT));
    const float cos_outer = std::cos(light.outer_cone);
    const float cos_inner = std::cos(light.inner_cone);
    g.cone = glm::vec4(cos_outer, 1.0f / std::max(cos_inner - cos_outer, 1e-4f), 0, 0);
    return g;
}

SceneLighting lightingFor(const SceneData& scene) {
    SceneLighting lighting;
    lighting.sun_direction = glm::normalize(lighting.sun_direction);
    for (const auto& light : scene.lights) {
        if (light.type == LightType::Directional) {
            lighting.sun_direction = -glm::normalize(light.direction);
            lighting.sun_radiance = light.color * light.intensity;
            break;
        }
    }
    for (const auto& light : scene.lights) {
        if (light.type == LightType::Directional) continue;
        lighting.lights.push_back(toGpuLight(light));
    }
    std::stable_sort(lighting.lights.begin(), lighting.lights.end(),
                     [](const gpu::LightGpu& a, const gpu::LightGpu& b) {
                         return a.color_intensity.w > b.color_intensity.w;
                     });
    lighting.emissive_triangles = collectEmissiveTriangles(scene);
    return lighting;
}

}  // namespace lantern::render
