#include "render/ReferencePass.h"

#include <cassert>

#include "render/PassHelpers.h"
#include "render/Pipelines.h"
#include "render/RtShadowPass.h"
#include "shared/Gpu.h"
#include "spv/Reference.comp.h"
#include "spv/Reference.rgen.h"
#include "vk/VkCheck.h"

namespace lantern::render {

ReferencePass::ReferencePass(const vk::Device& device, const ReferencePassDesc& desc)
    : m_device(device), m_path(device.rayPath()), m_triangles(desc.triangle_count) {
    assert(m_path != vk::RayPath::None);
    const VkDevice dev = m_device.handle();
    const VkShaderStageFlags stage = RtShadowPass::shaderStages(m_path);
    // Bindings 2-4 are RtAlpha.glsl's; 1 is RtShadowPass's masks, unused here; 5 the
    // emissive triangles.
    const VkDescriptorSetLayoutBinding bindings[5] = {
        {0, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, stage, nullptr},
        {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stage, nullptr},
        {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stage, nullptr},
        {4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stage, nullptr},
        {5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stage, nullptr}};
    const VkDescriptorBindingFlags flags[5] = {0, 0, 0, 0, 0};
    m_layout = {dev, createSetLayout(dev, bindings, flags)};

    const VkDescriptorSetLayout sets[4] = {desc.scene_layout, desc.gbuffer_layout, m_layout.get(),
                                           desc.hdr_layout};
    const VkPushConstantRange push{stage, 0, sizeof(gpu::ReferencePush)};
    const VkPipelineLayout pipeline_layout = createPipelineLayout(dev, sets, push);
    m_pipeline_layout = {dev, pipeline_layout};
    if (m_path == vk::RayPath::Query) {
        m_pipeline = createComputePipeline(dev, pipeline_layout, desc.cache,
                                           LANTERN_SHADER(kSpv_Reference_comp));
    } else {
        const ShaderCode raygen = LANTERN_SHADER(kSpv_Reference_rgen);
        m_rt = std::make_unique<ShadowRayPipeline>(m_device, pipeline_layout, desc.cache,
                                                   std::span(&raygen, 1));
    }

    const uint32_t slots = uint32_t(desc.tlas.size());
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, slots},
                                           {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4 * slots}};
    const VkDescriptorPool pool_handle = createPool(dev, slots, sizes);
    m_pool = {dev, pool_handle};
    const VkDescriptorBufferInfo buffers[4] = {{desc.geometries, 0, VK_WHOLE_SIZE},
                                               {desc.indices, 0, VK_WHOLE_SIZE},
                                               {desc.vertices, 0, VK_WHOLE_SIZE},
                                               {desc.triangles, 0, VK_WHOLE_SIZE}};
    for (uint32_t s = 0; s < slots; ++s) {
        const VkDescriptorSet set = allocateSet(dev, pool_handle, m_layout.get());
        m_sets.push_back(set);
        const VkWriteDescriptorSetAccelerationStructureKHR as = tlasWrite(desc.tlas[s]);
        VkWriteDescriptorSet w[5];
        for (auto& write : w) write = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w[0].pNext = &as;
        w[0].dstSet = set;
        w[0].dstBinding = 0;
        w[0].descriptorCount = 1;
        w[0].descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
        for (uint32_t b = 0; b < 4; ++b) {
            w[1 + b].dstSet = set;
            w[1 + b].dstBinding = 2 + b;
            w[1 + b].descriptorCount = 1;
            w[1 + b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            w[1 + b].pBufferInfo = &buffers[b];
        }
        vkUpdateDescriptorSets(dev, 5, w, 0, nullptr);
    }
}

VkPipelineStageFlags2 ReferencePass::stage() const {
    return m_path == vk::RayPath::Query ? VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
                                        : VK_PIPELINE_STAGE_2_RAY_TRACING_SHADER_BIT_KHR;
}

void ReferencePass::record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                           VkDescriptorSet gbuffer_set, VkDescriptorSet hdr_set, uint32_t view,
                           uint32_t width, uint32_t height, uint32_t flags, uint32_t spp,
                           uint32_t seed) {
    const VkPipelineBindPoint bind =
        m_rt ? VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR : VK_PIPELINE_BIND_POINT_COMPUTE;
    const VkDescriptorSet sets[4] = {scene_set, gbuffer_set, m_sets[slot], hdr_set};
    vkCmdBindDescriptorSets(cmd, bind, m_pipeline_layout.get(), 0, 4, sets, 0, nullptr);
    const gpu::ReferencePush push{view, flags, spp, seed, m_triangles, 0, 0, 0};
    vkCmdPushConstants(cmd, m_pipeline_layout.get(), RtShadowPass::shaderStages(m_path), 0,
                       sizeof(push), &push);
    if (m_rt) {
        m_rt->trace(cmd, 0, width, height);
        return;
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, m_pipeline.get());
    const uint32_t g = LANTERN_RT_GROUP;
    vkCmdDispatch(cmd, (width + g - 1) / g, (height + g - 1) / g, 1);
}

}  // namespace lantern::render
