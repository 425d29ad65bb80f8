#include "render/EmissiveTriangles.h"

#include <algorithm>

namespace lantern::render {

std::vector<gpu::EmissiveTriangleGpu> collectEmissiveTriangles(const SceneData& scene) {
    std::vector<gpu::EmissiveTriangleGpu> out;
    for (const InstanceData& instance : scene.instances) {
        if (instance.mesh >= scene.meshes.size()) continue;
        const glm::mat3 linear(instance.world);
        const bool mirrored = glm::determinant(linear) < 0.0f;
        for (uint32_t p : scene.meshes[instance.mesh].primitives) {
            const PrimitiveData& prim = scene.primitives[p];
            if (prim.material < 0 || size_t(prim.material) >= scene.materials.size()) continue;
            const MaterialData& m = scene.materials[size_t(prim.material)];
            const glm::vec3 emission = m.emissive_factor * m.emissive_strength;
            if (std::max({emission.r, emission.g, emission.b}) <= 0.0f || m.water) continue;
            for (uint32_t i = 0; i + 2 < prim.index_count; i += 3) {
                glm::vec3 c[3];
                for (uint32_t k = 0; k < 3; ++k) {
                    const uint32_t v = prim.vertex_offset + scene.indices[prim.first_index + i + k];
                    c[k] = glm::vec3(instance.world * glm::vec4(scene.vertices[v].position, 1.0f));
                }
                glm::vec3 e1 = c[1] - c[0], e2 = c[2] - c[0];
                if (mirrored) std::swap(e1, e2);
                const float area = 0.5f * glm::length(glm::cross(e1, e2));
                if (!(area > 1e-10f)) continue;
                gpu::EmissiveTriangleGpu t{};
                t.p0_area = glm::vec4(c[0], area);
                t.e1 = glm::vec4(e1, 0.0f);
                t.e2 = glm::vec4(e2, 0.0f);
                t.emission = glm::vec4(emission, m.double_sided ? 1.0f : 0.0f);
                out.push_back(t);
            }
        }
    }
    // The power CDF in e1.w, for the reference's draws by power (a binary search).
    double total = 0.0;
    for (const gpu::EmissiveTriangleGpu& t : out) total += emissivePower(t);
    double running = 0.0;
    for (gpu::EmissiveTriangleGpu& t : out) {
        running += emissivePower(t);
        t.e1.w = total > 0.0 ? float(running / total) : 0.0f;
    }
    if (!out.empty() && total > 0.0) out.back().e1.w = 1.0f;
    return out;
}

float emissivePower(const gpu::EmissiveTriangleGpu& triangle) {
    const glm::vec3 e{triangle.emission};
    const float lum = 0.2126f * e.r + 0.7152f * e.g + 0.0722f * e.b;
    const float sides = triangle.emission.w > 0.5f ? 2.0f : 1.0f;
    // pi x area x L x sides is the power; / 4 pi for lightPower's unit.
    return std::max(lum * triangle.p0_area.w * sides * 0.25f, 0.0f);
}

}  // namespace lantern::render
