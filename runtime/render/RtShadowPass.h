// RtShadowPass: the rt-shadows tier's shadow mask pass, one per view after its G-buffer:
// a compute shader with ray queries (RtShadowQuery.comp) or, on a device with RT pipelines
// but no ray query (the H100's driver), a ray generation + miss shader pipeline with its
// shader binding table (RtShadow.rgen/.rmiss, the hit group's any-hit shader RtShadow.rahit
// alpha-testing masked geometry). Both write the same RGBA8 mask (sun, then
// the cluster's first lights: shaders/RtShadow.glsl) that the deferred lighting pass reads.
//
// Contract: render thread; created at renderer start on a Device whose rayPath() is the
// path asked for. Owns its set 2 layout (the TLAS, the views' mask images as storage, the
// alpha test's geometry table, indices and vertices), the
// pipeline layout (sets 0 scene, 1 G-buffer, 2 this), the pipeline, the SBT and one set
// per frame slot, and on the pipeline path the ShadowRayPipeline (with its SBT); the masks stay
// in GENERAL layout for their whole life.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "render/ShadowRayPipeline.h"
#include "vk/Device.h"
#include "vk/Owned.h"
#include "vk/Resources.h"

namespace lantern::render {

struct RtShadowPassDesc {
    vk::RayPath path = vk::RayPath::Query;
    VkDescriptorSetLayout scene_layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout gbuffer_layout = VK_NULL_HANDLE;
    VkPipelineCache cache = VK_NULL_HANDLE;
    std::vector<VkAccelerationStructureKHR> tlas;  // per frame slot
    std::vector<VkImageView> masks;                // per view
    // The alpha test's inputs (shaders/RtAlpha.glsl): RtScene's geometry table and the
    // scene's index and vertex buffers, read as storage buffers.
    VkBuffer geometries = VK_NULL_HANDLE;
    VkBuffer indices = VK_NULL_HANDLE;
    VkBuffer vertices = VK_NULL_HANDLE;
};

class RtShadowPass {
public:
    RtShadowPass(const vk::Device& device, const RtShadowPassDesc& desc);
    RtShadowPass(const RtShadowPass&) = delete;
    RtShadowPass& operator=(const RtShadowPass&) = delete;

    // The shader stage that traces (the TLAS build's and the masks' barriers name it).
    VkPipelineStageFlags2 stage() const;
    // The stages set 0 and 1 must list for this pass's shaders.
    static VkShaderStageFlags shaderStages(vk::RayPath path);
    vk::RayPath path() const { return m_path; }

    // Writes view `view`'s mask over width x height pixels (its G-buffer already sampled-
    // readable); the caller orders it against the lighting pass that reads it.
    // `sun_only`: the sun's ray alone (restir-di traces the point lights' own).
    void record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                VkDescriptorSet gbuffer_set, uint32_t view, uint32_t width, uint32_t height,
                bool sun_only = false);

private:
    void createLayouts(const RtShadowPassDesc& desc);
    void writeSets(const RtShadowPassDesc& desc);
    void createQueryPipeline(VkPipelineCache cache);
    void createRtPipeline(VkPipelineCache cache);

    const vk::Device& m_device;
    vk::RayPath m_path;
    vk::Owned<VkDescriptorSetLayout> m_layout;
    vk::Owned<VkPipelineLayout> m_pipeline_layout;
    vk::Owned<VkDescriptorPool> m_pool;
    vk::Owned<VkPipeline> m_pipeline;         // Query
    std::unique_ptr<ShadowRayPipeline> m_rt;  // Pipeline: its SBT too
    std::vector<VkDescriptorSet> m_sets;      // per frame slot
};

}  // namespace lantern::render
