// SceneGpu: one copy of a loaded scene in GPU memory, shared by every view.
// Contract: built once from SceneData on the render thread (uploads wait for the GPU
// then, never per frame); owns its buffers, images and samplers; read-only after.
// Draw items refer to instances and materials by index into its GPU buffers.
// Failure: create() returns an error naming the asset when the device cannot hold the
// scene ("scene.gltf: images[3] ('a.png'): cannot allocate 256 MiB of device memory:
// VK_ERROR_OUT_OF_DEVICE_MEMORY", or an image over maxImageDimension2D); whatever it
// had uploaded by then is freed: nothing is left half-built.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "core/Result.h"
#include "scene/SceneData.h"
#include "shared/Gpu.h"
#include "vk/Resources.h"

namespace lantern::vk {
class Device;
struct PhysicalDeviceInfo;
class ImmediateCommands;
}  // namespace lantern::vk

namespace lantern::render {

struct DrawItem {
    uint32_t instance = 0;
    uint32_t material = 0;
    uint32_t first_index = 0;
    uint32_t index_count = 0;
    int32_t vertex_offset = 0;
    AlphaMode alpha_mode = AlphaMode::Opaque;
    bool double_sided = false;
    bool cast_shadow = true;
    uint32_t hidden_in_views = 0;  // bit v: skipped in view v
    glm::vec3 world_center{0.0f};  // for back-to-front sorting of blended draws
    glm::vec3 bounds_min{0.0f};    // world-space box (object space in the mesh templates)
    glm::vec3 bounds_max{0.0f};
    // The primitive in its mesh's coarse level (a mesh named "<name>.lod1" with as many
    // primitives): drawn in a view where the draw is a few pixels wide (DrawLists.h).
    // lod_index_count 0: the mesh has none.
    uint32_t lod_first_index = 0;
    uint32_t lod_index_count = 0;
    int32_t lod_vertex_offset = 0;
};

// A bindless slot: one image sampled through one sampler.
struct TextureSlot {
    uint32_t image = 0;
    uint32_t sampler = 0;
};

// The anisotropy the scene's textures are sampled with on this device (0: off).
float textureAnisotropy(const vk::PhysicalDeviceInfo& info);

class SceneGpu {
public:
    static Result<std::unique_ptr<SceneGpu>> create(const vk::Device& device,
                                                    vk::ImmediateCommands& commands,
                                                    const SceneData& scene);

    VkBuffer vertexBuffer() const { return m_vertices.handle(); }
    // With ray tracing on (Device::rayPath()), both are acceleration structure build input.
    const vk::Buffer& vertices() const { return m_vertices; }
    const vk::Buffer& indices() const { return m_indices; }
    uint32_t vertexCount() const { return m_vertex_count; }
    VkBuffer indexBuffer() const { return m_indices.handle(); }
    const vk::Buffer& materialBuffer() const { return m_materials; }
    const std::vector<DrawItem>& draws() const { return m_draws; }
    const std::vector<gpu::InstanceGpu>& staticInstances() const { return m_static_instances; }
    uint32_t meshCount() const { return static_cast<uint32_t>(m_mesh_draws.size()); }
    // The primitives of `mesh` (object space, instance 0) and the mesh of static instance i.
    const std::vector<DrawItem>& meshDraws(uint32_t mesh) const { return m_mesh_draws[mesh]; }
    uint32_t staticInstanceMesh(uint32_t i) const { return m_static_meshes[i]; }
    // Draws of `mesh` placed by `world` as instance `instance` (its slot in the frame's
    // instance buffer), appended to `out`.
    void appendDraws(uint32_t mesh, uint32_t instance, const glm::mat4& world,
                     std::vector<DrawItem>& out) const;
    // Image views and samplers for descriptor slots [0, textureCount()).
    uint32_t textureCount() const { return static_cast<uint32_t>(m_slots.size()); }
    VkImageView textureView(uint32_t slot) const { return m_images[m_slots[slot].image].view(); }
    VkSampler textureSampler(uint32_t slot) const {
        return m_samplers[m_slots[slot].sampler].handle();
    }
    glm::vec3 boundsMin() const { return m_bounds_min; }
    glm::vec3 boundsMax() const { return m_bounds_max; }
    uint64_t triangleCount() const { return m_triangles; }

private:
    explicit SceneGpu(const SceneData& scene);
    Result<void> uploadGeometry(const vk::Device& device, vk::ImmediateCommands& commands,
                                const SceneData& scene);
    Result<void> uploadTextures(const vk::Device& device, vk::ImmediateCommands& commands,
                                const SceneData& scene);
    Result<void> buildMaterials(const vk::Device& device, vk::ImmediateCommands& commands,
                                const SceneData& scene);
    void buildDraws(const SceneData& scene);
    void attachLods(const SceneData& scene);
    int32_t slotFor(const TextureRef& ref);
    int32_t slotForImage(uint32_t image, uint32_t sampler);
    Result<int32_t> packedOcclusionSlot(const vk::Device& device, vk::ImmediateCommands& commands,
                                        const SceneData& scene, const MaterialData& m);

    vk::Buffer m_vertices;
    vk::Buffer m_indices;
    vk::Buffer m_materials;
    std::vector<vk::Image> m_images;      // [0] is a 1x1 white default
    std::vector<vk::Sampler> m_samplers;  // [0] is the glTF default sampler
    std::vector<TextureSlot> m_slots;
    // (metallic-roughness image, occlusion image) → their packed image in m_images.
    std::vector<std::pair<std::pair<int32_t, int32_t>, uint32_t>> m_packed;
    std::vector<DrawItem> m_draws;
    std::vector<std::vector<DrawItem>> m_mesh_draws;
    std::vector<gpu::InstanceGpu> m_static_instances;
    std::vector<uint32_t> m_static_meshes;
    uint32_t m_vertex_count = 0;
    glm::vec3 m_bounds_min{0.0f};
    glm::vec3 m_bounds_max{0.0f};
    uint64_t m_triangles = 0;
};

}  // namespace lantern::render
