#include "render/ShadowRayPipeline.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "spv/RtShadow.rahit.h"
#include "spv/RtShadow.rmiss.h"
#include "vk/Commands.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

VkDeviceSize alignUp(VkDeviceSize v, VkDeviceSize a) {
    return a <= 1 ? v : (v + a - 1) / a * a;
}

}  // namespace

// Groups: the ray generation shaders 0..n-1, then the miss shader, then a triangle hit group
// with only an any-hit shader (shadow rays skip closest hits; the any-hit shader runs on
// alpha-masked geometry alone, the rest is built opaque).
ShadowRayPipeline::ShadowRayPipeline(const vk::Device& device, VkPipelineLayout layout,
                                     VkPipelineCache cache, std::span<const ShaderCode> raygens) {
    assert(device.rayPath() == vk::RayPath::Pipeline && !raygens.empty());
    const VkDevice dev = device.handle();
    const uint32_t n = uint32_t(raygens.size());
    std::vector<vk::Owned<VkShaderModule>> modules;
    for (const ShaderCode& code : raygens)
        modules.emplace_back(dev, vk::createShaderModule(dev, code.code, code.size_bytes));
    modules.emplace_back(
        dev, vk::createShaderModule(dev, kSpv_RtShadow_rmiss, sizeof(kSpv_RtShadow_rmiss)));
    modules.emplace_back(
        dev, vk::createShaderModule(dev, kSpv_RtShadow_rahit, sizeof(kSpv_RtShadow_rahit)));
    std::vector<VkPipelineShaderStageCreateInfo> stages(n + 2);
    std::vector<VkRayTracingShaderGroupCreateInfoKHR> groups(n + 2);
    for (uint32_t i = 0; i < n + 2; ++i) {
        stages[i] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        stages[i].stage = i < n    ? VK_SHADER_STAGE_RAYGEN_BIT_KHR
                          : i == n ? VK_SHADER_STAGE_MISS_BIT_KHR
                                   : VK_SHADER_STAGE_ANY_HIT_BIT_KHR;
        stages[i].module = modules[i].get();
        stages[i].pName = "main";
        groups[i] = {VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
        groups[i].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
        groups[i].generalShader = i <= n ? i : VK_SHADER_UNUSED_KHR;
        groups[i].closestHitShader = VK_SHADER_UNUSED_KHR;
        groups[i].anyHitShader = VK_SHADER_UNUSED_KHR;
        groups[i].intersectionShader = VK_SHADER_UNUSED_KHR;
    }
    groups[n + 1].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR;
    groups[n + 1].anyHitShader = n + 1;
    VkRayTracingPipelineCreateInfoKHR info{VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR};
    info.stageCount = n + 2;
    info.pStages = stages.data();
    info.groupCount = n + 2;
    info.pGroups = groups.data();
    info.maxPipelineRayRecursionDepth = 1;
    info.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(
        vkCreateRayTracingPipelinesKHR(dev, VK_NULL_HANDLE, cache, 1, &info, nullptr, &pipeline));
    m_pipeline = {dev, pipeline};

    const auto& limits = device.info();
    const VkDeviceSize handle = limits.sbt_handle_size;
    const VkDeviceSize stride = alignUp(handle, limits.sbt_handle_alignment);
    const VkDeviceSize base = std::max<VkDeviceSize>(limits.sbt_base_alignment, 1);
    const VkDeviceSize region = alignUp(stride, base);  // one record per region
    std::vector<uint8_t> handles(handle * (n + 2));
    VK_CHECK(vkGetRayTracingShaderGroupHandlesKHR(dev, pipeline, 0, n + 2, handles.size(),
                                                  handles.data()));
    m_sbt = vk::Buffer(device, {region * (n + 2) + base,
                                VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR |
                                    VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                                vk::MemoryUse::Upload});
    const VkDeviceAddress address = m_sbt.deviceAddress();
    const VkDeviceAddress first = alignUp(address, base);
    auto* bytes = static_cast<uint8_t*>(m_sbt.mapped()) + (first - address);
    for (uint32_t g = 0; g < n + 2; ++g)
        std::memcpy(bytes + g * region, &handles[g * handle], handle);
    for (uint32_t g = 0; g < n; ++g)  // a raygen region's stride must equal its size
        m_raygen.push_back({first + g * region, region, region});
    m_miss = {first + n * region, stride, stride};
    m_hit = {first + (n + 1) * region, stride, stride};
}

void ShadowRayPipeline::trace(VkCommandBuffer cmd, uint32_t raygen, uint32_t width,
                              uint32_t height) const {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, m_pipeline.get());
    vkCmdTraceRaysKHR(cmd, &m_raygen.at(raygen), &m_miss, &m_hit, &m_callable, width, height, 1);
}

}  // namespace lantern::render
