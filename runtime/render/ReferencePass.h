// ReferencePass: the reference of the direct light (`lantern render --reference`,
// RenderToggles::reference), one compute dispatch per view in place of the deferred
// lighting pass: per G-buffer pixel every light of the frame with its own ray-query shadow
// ray, N points on the emissive triangles (`--spp N`, by power) each with its own ray, the
// sun with one, the sky's ambient and the emissive as the deferred pass has them
// (shaders/Reference.comp) — no tiles, no cluster cap, no reuse. It is what the tiers'
// direct light is measured against (relMSE, image/ImageMetrics.h). Not included: shadows
// of the sky's ambient (the deferred pass has none either), blended surfaces (water, glass:
// the forward pass draws them over it as at every tier), indirect light.
//
// Contract: render thread; created at renderer start on a device whose rayPath() is Query
// (the shader uses GL_EXT_ray_query; a device with only the RT pipeline has no reference)
// and whose lighting passes run as compute (it writes hdr as a storage image). Owns its set
// 2 layout (the TLAS, the alpha test's geometry table, indices and vertices: RtAlpha.glsl's
// bindings; the emissive triangles), the pipeline layout (sets 0 scene, 1 G-buffer, 2 this, 3 the
// view's hdr storage image), the pipeline and one set per frame slot. Borrows the TLASes (RtScene).
#pragma once

#include <cstdint>
#include <vector>

#include "vk/Device.h"
#include "vk/Owned.h"

namespace lantern::render {

// Samples per pixel of `--reference --spp N` unless told.
constexpr uint32_t kReferenceDefaultSpp = 64;

struct ReferencePassDesc {
    VkDescriptorSetLayout scene_layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout gbuffer_layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout hdr_layout = VK_NULL_HANDLE;  // one storage image (Renderer's)
    VkPipelineCache cache = VK_NULL_HANDLE;
    std::vector<VkAccelerationStructureKHR> tlas;  // per frame slot
    VkBuffer geometries = VK_NULL_HANDLE;          // RtScene's geometry table
    VkBuffer indices = VK_NULL_HANDLE;
    VkBuffer vertices = VK_NULL_HANDLE;
    VkBuffer triangles = VK_NULL_HANDLE;  // the emissive triangles (at least one entry)
    uint32_t triangle_count = 0;
};

class ReferencePass {
public:
    ReferencePass(const vk::Device& device, const ReferencePassDesc& desc);
    ReferencePass(const ReferencePass&) = delete;
    ReferencePass& operator=(const ReferencePass&) = delete;

    // Adds view `view`'s light onto its hdr (GENERAL, its emissive written, its G-buffer
    // sampled-readable) over width x height pixels. `flags`: LANTERN_REFERENCE_* (Gpu.h);
    // `spp`: emissive-light samples per pixel (by power); `seed`: their random numbers.
    void record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                VkDescriptorSet gbuffer_set, VkDescriptorSet hdr_set, uint32_t view, uint32_t width,
                uint32_t height, uint32_t flags, uint32_t spp, uint32_t seed);

private:
    const vk::Device& m_device;
    uint32_t m_triangles = 0;
    vk::Owned<VkDescriptorSetLayout> m_layout;
    vk::Owned<VkPipelineLayout> m_pipeline_layout;
    vk::Owned<VkDescriptorPool> m_pool;
    vk::Owned<VkPipeline> m_pipeline;
    std::vector<VkDescriptorSet> m_sets;  // per frame slot
};

}  // namespace lantern::render
