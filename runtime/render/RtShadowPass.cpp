#include "render/RtShadowPass.h"

#include <cassert>

#include "render/PassHelpers.h"
#include "render/Pipelines.h"
#include "shared/Gpu.h"
#include "spv/RtShadow.rgen.h"
#include "spv/RtShadowQuery.comp.h"
#include "vk/Commands.h"
#include "vk/VkCheck.h"

namespace lantern::render {

VkShaderStageFlags RtShadowPass::shaderStages(vk::RayPath path) {
    switch (path) {
        case vk::RayPath::Query:
            return VK_SHADER_STAGE_COMPUTE_BIT;
        case vk::RayPath::Pipeline:
            return VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_ANY_HIT_BIT_KHR;
        case vk::RayPath::None:
            break;
    }
    return 0;
}

RtShadowPass::RtShadowPass(const vk::Device& device, const RtShadowPassDesc& desc)
    : m_device(device), m_path(desc.path) {
    assert(desc.path != vk::RayPath::None && desc.path == device.rayPath());
    createLayouts(desc);
    writeSets(desc);
    if (m_path == vk::RayPath::Query)
        createQueryPipeline(desc.cache);
    else
        createRtPipeline(desc.cache);
}

VkPipelineStageFlags2 RtShadowPass::stage() const {
    return m_path == vk::RayPath::Query ? VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
                                        : VK_PIPELINE_STAGE_2_RAY_TRACING_SHADER_BIT_KHR;
}

void RtShadowPass::createLayouts(const RtShadowPassDesc& desc) {
    const VkDevice dev = m_device.handle();
    const VkShaderStageFlags stages = shaderStages(m_path);
    const VkDescriptorSetLayoutBinding bindings[5] = {
        {0, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, stages, nullptr},
        {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, LANTERN_MAX_VIEWS, stages, nullptr},
        {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stages, nullptr},
        {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stages, nullptr},
        {4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, stages, nullptr}};
    const VkDescriptorBindingFlags flags[5] = {0, VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT, 0, 0,
                                               0};
    const VkDescriptorSetLayout layout = createSetLayout(dev, bindings, flags);
    m_layout = {dev, layout};

    const VkDescriptorSetLayout sets[3] = {desc.scene_layout, desc.gbuffer_layout, layout};
    const VkPushConstantRange push{stages, 0, sizeof(gpu::DrawPush)};
    const VkPipelineLayout pipeline_layout = createPipelineLayout(dev, sets, push);
    m_pipeline_layout = {dev, pipeline_layout};
}

void RtShadowPass::writeSets(const RtShadowPassDesc& desc) {
    const VkDevice dev = m_device.handle();
    const uint32_t slots = uint32_t(desc.tlas.size());
    const VkDescriptorPoolSize sizes[3] = {
        {VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, slots},
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, LANTERN_MAX_VIEWS * slots},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 3 * slots}};
    const VkDescriptorPool pool_handle = createPool(dev, slots, sizes);
    m_pool = {dev, pool_handle};
    std::vector<VkDescriptorImageInfo> masks;
    for (VkImageView v : desc.masks) masks.push_back({VK_NULL_HANDLE, v, VK_IMAGE_LAYOUT_GENERAL});
    const VkDescriptorBufferInfo buffers[3] = {{desc.geometries, 0, VK_WHOLE_SIZE},
                                               {desc.indices, 0, VK_WHOLE_SIZE},
                                               {desc.vertices, 0, VK_WHOLE_SIZE}};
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
        w[1].dstSet = set;
        w[1].dstBinding = 1;
        w[1].descriptorCount = uint32_t(masks.size());
        w[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
        w[1].pImageInfo = masks.data();
        for (uint32_t b = 0; b < 3; ++b) {
            w[2 + b].dstSet = set;
            w[2 + b].dstBinding = 2 + b;
            w[2 + b].descriptorCount = 1;
            w[2 + b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            w[2 + b].pBufferInfo = &buffers[b];
        }
        vkUpdateDescriptorSets(dev, 5, w, 0, nullptr);
    }
}

void RtShadowPass::createQueryPipeline(VkPipelineCache cache) {
    const VkDevice dev = m_device.handle();
    vk::Owned<VkShaderModule> module(
        dev, vk::createShaderModule(dev, kSpv_RtShadowQuery_comp, sizeof(kSpv_RtShadowQuery_comp)));
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = module.get();
    info.stage.pName = "main";
    info.layout = m_pipeline_layout.get();
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(vkCreateComputePipelines(dev, cache, 1, &info, nullptr, &pipeline));
    m_pipeline = {dev, pipeline};
}

void RtShadowPass::createRtPipeline(VkPipelineCache cache) {
    const ShaderCode raygen = LANTERN_SHADER(kSpv_RtShadow_rgen);
    m_rt = std::make_unique<ShadowRayPipeline>(m_device, m_pipeline_layout.get(), cache,
                                               std::span(&raygen, 1));
}

void RtShadowPass::record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                          VkDescriptorSet gbuffer_set, uint32_t view, uint32_t width,
                          uint32_t height, bool sun_only) {
    const VkPipelineBindPoint bind = m_path == vk::RayPath::Query
                                         ? VK_PIPELINE_BIND_POINT_COMPUTE
                                         : VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR;
    if (m_path == vk::RayPath::Query) vkCmdBindPipeline(cmd, bind, m_pipeline.get());
    const VkDescriptorSet sets[3] = {scene_set, gbuffer_set, m_sets[slot]};
    vkCmdBindDescriptorSets(cmd, bind, m_pipeline_layout.get(), 0, 3, sets, 0, nullptr);
    const gpu::DrawPush push{0, 0, view, sun_only ? LANTERN_RT_SHADOW_SUN_ONLY : 0u};
    vkCmdPushConstants(cmd, m_pipeline_layout.get(), shaderStages(m_path), 0, sizeof(push), &push);
    if (m_path == vk::RayPath::Query) {
        const uint32_t g = LANTERN_RT_GROUP;
        vkCmdDispatch(cmd, (width + g - 1) / g, (height + g - 1) / g, 1);
    } else {
        m_rt->trace(cmd, 0, width, height);
    }
}

}  // namespace lantern::render
