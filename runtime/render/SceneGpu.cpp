#include "render/SceneGpu.h"

#include <algorithm>
#include <string>
#include <string_view>

#include "render/Upload.h"
#include "shared/Gpu.h"
#include "vk/Device.h"

namespace lantern::render {

namespace {

VkFilter toVk(Filter f) {
    return f == Filter::Nearest ? VK_FILTER_NEAREST : VK_FILTER_LINEAR;
}

VkSamplerAddressMode toVk(Wrap w) {
    switch (w) {
        case Wrap::ClampToEdge:
            return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
        case Wrap::MirroredRepeat:
            return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
        default:
            return VK_SAMPLER_ADDRESS_MODE_REPEAT;
    }
}

vk::SamplerDesc toVk(const SamplerData& s, float anisotropy) {
    vk::SamplerDesc d;
    d.mag_filter = toVk(s.mag_filter);
    d.min_filter = toVk(s.min_filter);
    d.mip_mode = s.mip_filter == MipFilter::Nearest ? VK_SAMPLER_MIPMAP_MODE_NEAREST
                                                    : VK_SAMPLER_MIPMAP_MODE_LINEAR;
    d.max_lod = s.mip_filter == MipFilter::None ? 0.25f : VK_LOD_CLAMP_NONE;
    d.address_u = toVk(s.wrap_s);
    d.address_v = toVk(s.wrap_t);
    d.anisotropy = s.mip_filter == MipFilter::Linear ? anisotropy : 0.0f;
    return d;
}

}  // namespace

// 8x where the hardware filters; none on a CPU device, where every extra anisotropic
// probe is shader work: lavapipe's arena G-buffer pass measured 15.2 ms with 8x and
// 9.2 ms without (640x360, one view), for a slight blur of grazing floors.
float textureAnisotropy(const vk::PhysicalDeviceInfo& info) {
    if (!info.sampler_anisotropy || info.type == VK_PHYSICAL_DEVICE_TYPE_CPU) return 0.0f;
    return 8.0f;
}

SceneGpu::SceneGpu(const SceneData& scene)
    : m_bounds_min(scene.bounds_min), m_bounds_max(scene.bounds_max) {}

Result<std::unique_ptr<SceneGpu>> SceneGpu::create(const vk::Device& device,
                                                   vk::ImmediateCommands& commands,
                                                   const SceneData& scene) {
    std::unique_ptr<SceneGpu> gpu(new SceneGpu(scene));
    if (auto r = gpu->uploadGeometry(device, commands, scene); !r) return makeError(r.error());
    if (auto r = gpu->uploadTextures(device, commands, scene); !r) return makeError(r.error());
    if (auto r = gpu->buildMaterials(device, commands, scene); !r) return makeError(r.error());
    gpu->buildDraws(scene);
    return gpu;
}

Result<void> SceneGpu::uploadGeometry(const vk::Device& device, vk::ImmediateCommands& commands,
                                      const SceneData& scene) {
    // With ray tracing on, the same buffers are the acceleration structures' build input
    // and the shadow rays' alpha test reads them (shaders/RtAlpha.glsl).
    const VkBufferUsageFlags rt =
        device.rayPath() == vk::RayPath::None
            ? 0
            : VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT |
                  VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR |
                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    auto vertices = uploadBuffer(device, commands, scene.vertices.data(),
                                 scene.vertices.size() * sizeof(Vertex),
                                 VK_BUFFER_USAGE_VERTEX_BUFFER_BIT | rt);
    if (!vertices) {
        return makeError(scene.source + ": meshes: vertex buffer of " +
                         std::to_string(scene.vertices.size()) + " vertices: " + vertices.error());
    }
    m_vertices = std::move(*vertices);
    m_vertex_count = static_cast<uint32_t>(scene.vertices.size());
    auto indices = uploadBuffer(device, commands, scene.indices.data(),
                                scene.indices.size() * sizeof(uint32_t),
                                VK_BUFFER_USAGE_INDEX_BUFFER_BIT | rt);
    if (!indices) {
        return makeError(scene.source + ": meshes: index buffer of " +
                         std::to_string(scene.indices.size()) + " indices: " + indices.error());
    }
    m_indices = std::move(*indices);
    // Instances go into every frame slot's buffer (see Renderer), next to the game's
    // dynamic ones, so only the CPU copy is kept here.
    m_static_instances.reserve(scene.instances.size());
    for (const auto& inst : scene.instances) {
        m_static_instances.push_back(
            {inst.world, glm::transpose(glm::inverse(inst.world)), glm::vec4(1.0f)});
        m_static_meshes.push_back(inst.mesh);
    }
    return {};
}

Result<void> SceneGpu::uploadTextures(const vk::Device& device, vk::ImmediateCommands& commands,
                                      const SceneData& scene) {
    const uint8_t white[4] = {255, 255, 255, 255};
    auto fallback = uploadTexture(device, commands, white, 1, 1, false);
    if (!fallback)
        return makeError(scene.source + ": the default white texture: " + fallback.error());
    m_images.push_back(std::move(*fallback));
    const uint32_t max_side = device.info().max_image_dimension_2d;
    for (const auto& image : scene.images) {
        const std::string where = (image.source.empty() ? scene.source : image.source) + ": " +
                                  (image.field.empty() ? image.name : image.field) + ": ";
        // The loader checked its own limit; the device's may be smaller, and creating
        // an image past it is invalid, not an error Vulkan would report.
        if (image.width > max_side || image.height > max_side) {
            return makeError(where + std::to_string(image.width) + "x" +
                             std::to_string(image.height) +
                             " exceeds the device's largest image side (maxImageDimension2D " +
                             std::to_string(max_side) + ")");
        }
        auto uploaded = uploadTexture(device, commands, image.rgba.data(), image.width,
                                      image.height, image.srgb);
        if (!uploaded) return makeError(where + uploaded.error());
        m_images.push_back(std::move(*uploaded));
    }
    const float anisotropy = textureAnisotropy(device.info());
    m_samplers.emplace_back(device, toVk(SamplerData{}, anisotropy));
    for (const auto& sampler : scene.samplers)
        m_samplers.emplace_back(device, toVk(sampler, anisotropy));
    m_slots.push_back({0, 0});
    return {};
}

int32_t SceneGpu::slotFor(const TextureRef& ref) {
    if (ref.image < 0) return -1;
    return slotForImage(static_cast<uint32_t>(ref.image + 1),
                        static_cast<uint32_t>(ref.sampler + 1));
}

int32_t SceneGpu::slotForImage(uint32_t image, uint32_t sampler) {
    const TextureSlot slot{image, sampler};
    for (size_t i = 0; i < m_slots.size(); ++i) {
        if (m_slots[i].image == slot.image && m_slots[i].sampler == slot.sampler) {
            return static_cast<int32_t>(i);
        }
    }
    m_slots.push_back(slot);
    return static_cast<int32_t>(m_slots.size() - 1);
}

// glTF's occlusion-roughness-metal layout: a material whose occlusion and
// metallic-roughness maps are separate images of one size, UV set and sampler gets one
// image of both (R: occlusion, G: roughness, B: metal; the MR map's red is unused), and
// both slots point at it, so the material shader fetches it once (Material.glsl reuses
// the fetch when the two slots and UV sets match). The texels are the same and mips are
// per channel, so the image is too; one fetch less a pixel where it applies (the
// arena's paving). -1: not packable.
Result<int32_t> SceneGpu::packedOcclusionSlot(const vk::Device& device,
                                              vk::ImmediateCommands& commands,
                                              const SceneData& scene, const MaterialData& m) {
    const TextureRef& mr = m.metallic_roughness;
    const TextureRef& ao = m.occlusion;
    if (mr.image < 0 || ao.image < 0 || mr.image == ao.image || mr.tex_coord != ao.tex_coord ||
        mr.sampler != ao.sampler)
        return -1;
    const ImageData& a = scene.images[static_cast<size_t>(mr.image)];
    const ImageData& b = scene.images[static_cast<size_t>(ao.image)];
    if (a.width != b.width || a.height != b.height || a.srgb || b.srgb ||
        a.rgba.size() != b.rgba.size())
        return -1;
    const auto key = std::make_pair(mr.image, ao.image);
    for (const auto& [k, image] : m_packed)
        if (k == key) return slotForImage(image, static_cast<uint32_t>(mr.sampler + 1));
    std::vector<uint8_t> rgba = a.rgba;
    for (size_t i = 0; i < rgba.size(); i += 4) rgba[i] = b.rgba[i];
    auto uploaded = uploadTexture(device, commands, rgba.data(), a.width, a.height, false);
    if (!uploaded) {
        return makeError((b.source.empty() ? scene.source : b.source) + ": " +
                         (b.field.empty() ? b.name : b.field) +
                         ": packed with its metallic-roughness map: " + uploaded.error());
    }
    m_images.push_back(std::move(*uploaded));
    const uint32_t image = static_cast<uint32_t>(m_images.size() - 1);
    m_packed.push_back({key, image});
    return slotForImage(image, static_cast<uint32_t>(mr.sampler + 1));
}

Result<void> SceneGpu::buildMaterials(const vk::Device& device, vk::ImmediateCommands& commands,
                                      const SceneData& scene) {
    std::vector<MaterialData> materials = scene.materials;
    materials.push_back(MaterialData{});  // glTF's default material, used by index -1
    std::vector<gpu::MaterialGpu> gpu_materials;
    for (const auto& m : materials) {
        gpu::MaterialGpu g{};
        g.base_color = m.base_color_factor;
        g.emissive = glm::vec4(m.emissive_factor * m.emissive_strength, m.alpha_cutoff);
        g.params =
            glm::vec4(m.metallic_factor, m.roughness_factor, m.normal.scale, m.occlusion.scale);
        g.texture_a = glm::ivec4(slotFor(m.base_color), slotFor(m.metallic_roughness),
                                 slotFor(m.normal), slotFor(m.occlusion));
        auto packed = packedOcclusionSlot(device, commands, scene, m);
        if (!packed) return makeError(packed.error());
        if (*packed >= 0) g.texture_a.y = g.texture_a.w = *packed;
        const TextureRef* refs[5] = {&m.base_color, &m.metallic_roughness, &m.normal, &m.occlusion,
                                     &m.emissive};
        int uv_bits = 0;
        for (int i = 0; i < 5; ++i) uv_bits |= refs[i]->tex_coord == 1 ? (1 << i) : 0;
        g.texture_b = glm::ivec4(slotFor(m.emissive), static_cast<int>(m.alpha_mode),
                                 m.double_sided ? 1 : 0, uv_bits);
        g.surface = glm::vec4(float(m.water ? LANTERN_SURFACE_WATER : LANTERN_SURFACE_STANDARD),
                              m.transmission, 0.0f, 0.0f);
        gpu_materials.push_back(g);
    }
    auto buffer = uploadBuffer(device, commands, gpu_materials.data(),
                               gpu_materials.size() * sizeof(gpu::MaterialGpu),
                               VK_BUFFER_USAGE_STORAGE_BUFFER_BIT);
    if (!buffer) return makeError(scene.source + ": materials: " + buffer.error());
    m_materials = std::move(*buffer);
    return {};
}

void SceneGpu::buildDraws(const SceneData& scene) {
    const uint32_t default_material = static_cast<uint32_t>(scene.materials.size());
    // One template per primitive of every mesh: static instances and the game's
    // dynamic ones are drawn from the same templates.
    m_mesh_draws.resize(scene.meshes.size());
    for (size_t mesh = 0; mesh < scene.meshes.size(); ++mesh) {
        for (uint32_t p : scene.meshes[mesh].primitives) {
            const auto& prim = scene.primitives[p];
            if (prim.index_count == 0) continue;
            DrawItem d;
            d.material =
                prim.material >= 0 ? static_cast<uint32_t>(prim.material) : default_material;
            d.first_index = prim.first_index;
            d.index_count = prim.index_count;
            d.vertex_offset = static_cast<int32_t>(prim.vertex_offset);
            if (prim.material >= 0) {
                const auto& m = scene.materials[static_cast<size_t>(prim.material)];
                d.alpha_mode = m.alpha_mode;
                d.double_sided = m.double_sided;
            }
            d.world_center = (prim.bounds_min + prim.bounds_max) * 0.5f;  // object space here
            d.bounds_min = prim.bounds_min;
            d.bounds_max = prim.bounds_max;
            m_mesh_draws[mesh].push_back(d);
        }
    }
    attachLods(scene);
    for (uint32_t i = 0; i < scene.instances.size(); ++i) {
        const auto& inst = scene.instances[i];
        appendDraws(inst.mesh, i, inst.world, m_draws);
        for (const DrawItem& d : m_mesh_draws[inst.mesh]) m_triangles += d.index_count / 3;
    }
    // Opaque first, then masked, then blended (sorted per view at record time).
    std::stable_sort(m_draws.begin(), m_draws.end(), [](const DrawItem& a, const DrawItem& b) {
        return static_cast<int>(a.alpha_mode) < static_cast<int>(b.alpha_mode);
    });
}

// "<name>.lod1" is the coarse level of mesh "<name>" when their primitives pair up.
void SceneGpu::attachLods(const SceneData& scene) {
    for (size_t lod = 0; lod < scene.meshes.size(); ++lod) {
        const std::string& name = scene.meshes[lod].name;
        constexpr std::string_view kSuffix = ".lod1";
        if (name.size() <= kSuffix.size() || !name.ends_with(kSuffix)) continue;
        const std::string base = name.substr(0, name.size() - kSuffix.size());
        for (size_t mesh = 0; mesh < scene.meshes.size(); ++mesh) {
            if (scene.meshes[mesh].name != base) continue;
            std::vector<DrawItem>& fine = m_mesh_draws[mesh];
            const std::vector<DrawItem>& coarse = m_mesh_draws[lod];
            if (fine.size() != coarse.size()) continue;
            for (size_t p = 0; p < fine.size(); ++p) {
                fine[p].lod_first_index = coarse[p].first_index;
                fine[p].lod_index_count = coarse[p].index_count;
                fine[p].lod_vertex_offset = coarse[p].vertex_offset;
            }
        }
    }
}

void SceneGpu::appendDraws(uint32_t mesh, uint32_t instance, const glm::mat4& world,
                           std::vector<DrawItem>& out) const {
    for (DrawItem d : m_mesh_draws[mesh]) {
        d.instance = instance;
        d.world_center = glm::vec3(world * glm::vec4(d.world_center, 1.0f));
        // The world box of the transformed object box: its centre moved, its half size
        // through |M| (Arvo 1990).
        const glm::vec3 half = (d.bounds_max - d.bounds_min) * 0.5f;
        const glm::mat3 m(world);
        const glm::vec3 extent =
            glm::abs(m[0]) * half.x + glm::abs(m[1]) * half.y + glm::abs(m[2]) * half.z;
        d.bounds_min = d.world_center - extent;
        d.bounds_max = d.world_center + extent;
        out.push_back(d);
    }
}

}  // namespace lantern::render
