// ReferencePass: the reference of the direct light (`lantern render --reference`,
// RenderToggles::reference), one compute dispatch per view in place of the deferred
// lighting pass: per G-buffer pixel every light of the frame with its own shadow ray, N
// points on the emissive triangles (`--spp N`, by power) each with its own ray, the sun with
// one, the sky's ambient and the emissive as the deferred pass has them
// (shaders/Reference.comp) — no tiles, no cluster cap, no reuse. It is what the tiers'
// direct light is measured against (relMSE, image/ImageMetrics.h). Not included: shadows
// of the sky's ambient (the deferred pass has none either), blended surfaces (water, glass:
// the forward pass draws them over it as at every tier), indirect light.
//
// Both ray paths, as RtShadowPass: by ray query a compute dispatch; on a device with RT
// pipelines only (the H100's driver) the same source built as a ray generation shader
// (Reference.rgen, shaders/RtPath.glsl) of a ShadowRayPipeline, launched per view.
//
// Contract: render thread; created at renderer start on a device with a ray path (the one it
// traces by) whose lighting passes run as compute (it writes hdr as a storage image; the
// renderer's storage layout lists the raygen stage on the pipeline path). Owns its set
// 2 layout (the TLAS, the alpha test's geometry table, indices and vertices: RtAlpha.glsl's
// bindings; the emissive triangles), the pipeline layout (sets 0 scene, 1 G-buffer, 2 this,
// 3 the view's hdr storage image), the pipeline (with its SBT on the pipeline path) and one set
// per frame slot. Borrows the TLASes (RtScene).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "render/ShadowRayPipeline.h"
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
    // The shader stage that traces and writes hdr (compute, or ray tracing).
    VkPipelineStageFlags2 stage() const;
    vk::RayPath path() const { return m_path; }

private:
    const vk::Device& m_device;
    vk::RayPath m_path;
    uint32_t m_triangles = 0;
    vk::Owned<VkDescriptorSetLayout> m_layout;
    vk::Owned<VkPipelineLayout> m_pipeline_layout;
    vk::Owned<VkDescriptorPool> m_pool;
    vk::Owned<VkPipeline> m_pipeline;         // Query
    std::unique_ptr<ShadowRayPipeline> m_rt;  // Pipeline
    std::vector<VkDescriptorSet> m_sets;      // per frame slot
};

}  // namespace lantern::render
