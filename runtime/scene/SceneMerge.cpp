#include "scene/SceneMerge.h"

namespace lantern {

namespace {

void offsetRef(TextureRef& ref, int32_t image_base, int32_t sampler_base) {
    if (ref.image >= 0) ref.image += image_base;
    if (ref.sampler >= 0) ref.sampler += sampler_base;
}

}  // namespace

uint32_t appendMeshes(SceneData& scene, const SceneData& extra) {
    const auto vertex_base = static_cast<uint32_t>(scene.vertices.size());
    const auto index_base = static_cast<uint32_t>(scene.indices.size());
    const auto primitive_base = static_cast<uint32_t>(scene.primitives.size());
    const auto mesh_base = static_cast<uint32_t>(scene.meshes.size());
    const auto material_base = static_cast<int32_t>(scene.materials.size());
    const auto image_base = static_cast<int32_t>(scene.images.size());
    const auto sampler_base = static_cast<int32_t>(scene.samplers.size());
    scene.vertices.insert(scene.vertices.end(), extra.vertices.begin(), extra.vertices.end());
    scene.indices.insert(scene.indices.end(), extra.indices.begin(), extra.indices.end());
    for (PrimitiveData p : extra.primitives) {
        p.first_index += index_base;
        p.vertex_offset += vertex_base;
        if (p.material >= 0) p.material += material_base;
        scene.primitives.push_back(p);
    }
    for (MeshData m : extra.meshes) {
        for (uint32_t& p : m.primitives) p += primitive_base;
        scene.meshes.push_back(std::move(m));
    }
    for (MaterialData m : extra.materials) {
        for (TextureRef* ref :
             {&m.base_color, &m.metallic_roughness, &m.normal, &m.occlusion, &m.emissive}) {
            offsetRef(*ref, image_base, sampler_base);
        }
        scene.materials.push_back(std::move(m));
    }
    scene.images.insert(scene.images.end(), extra.images.begin(), extra.images.end());
    scene.samplers.insert(scene.samplers.end(), extra.samplers.begin(), extra.samplers.end());
    return mesh_base;
}

int32_t findMesh(const SceneData& scene, const std::string& name) {
    for (size_t i = 0; i < scene.meshes.size(); ++i) {
        if (scene.meshes[i].name == name) return static_cast<int32_t>(i);
    }
    return -1;
}

}  // namespace lantern
