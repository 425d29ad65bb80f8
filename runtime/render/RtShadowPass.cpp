#include "render/RtShadowPass.h"

#include <cassert>
#include <cstring>

#include "render/PassHelpers.h"
#include "render/Pipelines.h"
#include "shared/Gpu.h"
#include "spv/RtShadow.rahit.h"
#include "spv/RtShadow.rgen.h"
#include "spv/RtShadow.rmiss.h"
#include "spv/RtShadowQuery.comp.h"
#include "vk/Commands.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

VkDeviceSize alignUp(VkDeviceSize v, VkDeviceSize a) {
    return a <= 1 ? v : (v + a - 1) / a * a;
}

}  // namespace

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
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 3;
    pl.pSetLayouts = sets;
    pl.pushConstantRangeCount = 1;
    pl.pPushConstantRanges = &push;
    VkPipelineLayout pipeline_layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreatePipelineLayout(dev, &pl, nullptr, &pipeline_layout));
    m_pipeline_layout = {dev, pipeline_layout};
}

void RtShadowPass::writeSets(const RtShadowPassDesc& desc) {
    const VkDevice dev = m_device.handle();
    const uint32_t slots = uint32_t(desc.tlas.size());
    const VkDescriptorPoolSize sizes[3] = {
        {VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, slots},
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, LANTERN_MAX_VIEWS * slots},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 3 * slots}};
    VkDescriptorPoolCreateInfo pool{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    pool.maxSets = slots;
    pool.poolSizeCount = 3;
    pool.pPoolSizes = sizes;
    VkDescriptorPool pool_handle = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(dev, &pool, nullptr, &pool_handle));
    m_pool = {dev, pool_handle};
    std::vector<VkDescriptorImageInfo> masks;
    for (VkImageView v : desc.masks) masks.push_back({VK_NULL_HANDLE, v, VK_IMAGE_LAYOUT_GENERAL});
    const VkDescriptorBufferInfo buffers[3] = {{desc.geometries, 0, VK_WHOLE_SIZE},
                                               {desc.indices, 0, VK_WHOLE_SIZE},
                                               {desc.vertices, 0, VK_WHOLE_SIZE}};
    for (uint32_t s = 0; s < slots; ++s) {
        VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        alloc.descriptorPool = pool_handle;
        alloc.descriptorSetCount = 1;
        const VkDescriptorSetLayout layout = m_layout.get();
        alloc.pSetLayouts = &layout;
        VkDescriptorSet set = VK_NULL_HANDLE;
        VK_CHECK(vkAllocateDescriptorSets(dev, &alloc, &set));
        m_sets.push_back(set);
        VkWriteDescriptorSetAccelerationStructureKHR as{
            VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR};
        as.accelerationStructureCount = 1;
        as.pAccelerationStructures = &desc.tlas[s];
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

// Groups: 0 ray generation, 1 miss, 2 a triangle hit group with only an any-hit shader
// (shadow rays skip closest hits; the any-hit shader runs on alpha-masked geometry alone,
// the rest is built opaque).
void RtShadowPass::createRtPipeline(VkPipelineCache cache) {
    const VkDevice dev = m_device.handle();
    vk::Owned<VkShaderModule> rgen(
        dev, vk::createShaderModule(dev, kSpv_RtShadow_rgen, sizeof(kSpv_RtShadow_rgen)));
    vk::Owned<VkShaderModule> rmiss(
        dev, vk::createShaderModule(dev, kSpv_RtShadow_rmiss, sizeof(kSpv_RtShadow_rmiss)));
    vk::Owned<VkShaderModule> rahit(
        dev, vk::createShaderModule(dev, kSpv_RtShadow_rahit, sizeof(kSpv_RtShadow_rahit)));
    VkPipelineShaderStageCreateInfo stages[3];
    for (auto& stage : stages) stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stages[0].stage = VK_SHADER_STAGE_RAYGEN_BIT_KHR;
    stages[0].module = rgen.get();
    stages[0].pName = "main";
    stages[1].stage = VK_SHADER_STAGE_MISS_BIT_KHR;
    stages[1].module = rmiss.get();
    stages[1].pName = "main";
    stages[2].stage = VK_SHADER_STAGE_ANY_HIT_BIT_KHR;
    stages[2].module = rahit.get();
    stages[2].pName = "main";
    VkRayTracingShaderGroupCreateInfoKHR groups[3];
    for (uint32_t g = 0; g < 3; ++g) {
        groups[g] = {VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
        groups[g].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
        groups[g].generalShader = g < 2 ? g : VK_SHADER_UNUSED_KHR;
        groups[g].closestHitShader = VK_SHADER_UNUSED_KHR;
        groups[g].anyHitShader = VK_SHADER_UNUSED_KHR;
        groups[g].intersectionShader = VK_SHADER_UNUSED_KHR;
    }
    groups[2].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR;
    groups[2].anyHitShader = 2;
    VkRayTracingPipelineCreateInfoKHR info{VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR};
    info.stageCount = 3;
    info.pStages = stages;
    info.groupCount = 3;
    info.pGroups = groups;
    info.maxPipelineRayRecursionDepth = 1;
    info.layout = m_pipeline_layout.get();
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(
        vkCreateRayTracingPipelinesKHR(dev, VK_NULL_HANDLE, cache, 1, &info, nullptr, &pipeline));
    m_pipeline = {dev, pipeline};

    const auto& limits = m_device.info();
    const VkDeviceSize handle = limits.sbt_handle_size;
    const VkDeviceSize stride = alignUp(handle, limits.sbt_handle_alignment);
    const VkDeviceSize base = std::max<VkDeviceSize>(limits.sbt_base_alignment, 1);
    const VkDeviceSize region = alignUp(stride, base);  // one record per region
    std::vector<uint8_t> handles(handle * 3);
    VK_CHECK(
        vkGetRayTracingShaderGroupHandlesKHR(dev, pipeline, 0, 3, handles.size(), handles.data()));
    m_sbt = vk::Buffer(m_device, {region * 3 + base,
                                  VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR |
                                      VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                                  vk::MemoryUse::Upload});
    const VkDeviceAddress address = m_sbt.deviceAddress();
    const VkDeviceAddress first = alignUp(address, base);
    auto* bytes = static_cast<uint8_t*>(m_sbt.mapped()) + (first - address);
    for (uint32_t g = 0; g < 3; ++g) std::memcpy(bytes + g * region, &handles[g * handle], handle);
    m_raygen = {first, region, region};  // the raygen region's stride must equal its size
    m_miss = {first + region, stride, stride};
    m_hit = {first + 2 * region, stride, stride};
}

void RtShadowPass::record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                          VkDescriptorSet gbuffer_set, uint32_t view, uint32_t width,
                          uint32_t height, bool sun_only) {
    const VkPipelineBindPoint bind = m_path == vk::RayPath::Query
                                         ? VK_PIPELINE_BIND_POINT_COMPUTE
                                         : VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR;
    vkCmdBindPipeline(cmd, bind, m_pipeline.get());
    const VkDescriptorSet sets[3] = {scene_set, gbuffer_set, m_sets[slot]};
    vkCmdBindDescriptorSets(cmd, bind, m_pipeline_layout.get(), 0, 3, sets, 0, nullptr);
    const gpu::DrawPush push{0, 0, view, sun_only ? LANTERN_RT_SHADOW_SUN_ONLY : 0u};
    vkCmdPushConstants(cmd, m_pipeline_layout.get(), shaderStages(m_path), 0, sizeof(push), &push);
    if (m_path == vk::RayPath::Query) {
        const uint32_t g = LANTERN_RT_GROUP;
        vkCmdDispatch(cmd, (width + g - 1) / g, (height + g - 1) / g, 1);
    } else {
        vkCmdTraceRaysKHR(cmd, &m_raygen, &m_miss, &m_hit, &m_callable, width, height, 1);
    }
}

}  // namespace lantern::render
