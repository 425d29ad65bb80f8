#include "render/ShadowRayPipeline.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "spv/RtClosest.rchit.h"
#include "spv/RtClosest.rmiss.h"
#include "spv/RtPrimary.rahit.h"
#include "spv/RtShadow.rahit.h"
#include "spv/RtShadow.rmiss.h"
#include "vk/Commands.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

VkDeviceSize alignUp(VkDeviceSize v, VkDeviceSize a) {
    return a <= 1 ? v : (v + a - 1) / a * a;
}

// A pipeline's shaders (one stage each) and groups, in SBT order.
struct PipelineShaders {
    std::vector<ShaderCode> codes;
    std::vector<VkShaderStageFlagBits> kinds;
    std::vector<VkRayTracingShaderGroupCreateInfoKHR> groups;
    uint32_t misses = 1;
    uint32_t hit_groups = 1;

    uint32_t add(ShaderCode code, VkShaderStageFlagBits kind) {
        codes.push_back(code);
        kinds.push_back(kind);
        return uint32_t(codes.size() - 1);
    }
    void group(VkRayTracingShaderGroupTypeKHR type, uint32_t general, uint32_t chit,
               uint32_t ahit) {
        VkRayTracingShaderGroupCreateInfoKHR g{
            VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR};
        g.type = type;
        g.generalShader = general;
        g.closestHitShader = chit;
        g.anyHitShader = ahit;
        g.intersectionShader = VK_SHADER_UNUSED_KHR;
        groups.push_back(g);
    }
};

// Shaders: the raygen shaders 0..n-1, then RtShadow.rmiss, RtShadow.rahit and, with closest
// hits, RtClosest.rmiss, RtClosest.rchit, RtPrimary.rahit. Groups: the raygens, the misses
// (shadow, closest), the triangle hit groups (shadow: any-hit only; alpha and primary:
// closest-hit + their any-hit). The any-hit shaders run on non-opaque geometry alone: the
// masked geometry, and all of it for PRIMARY rays (gl_RayFlagsNoOpaqueEXT).
PipelineShaders describe(std::span<const ShaderCode> raygens, RayHits hits) {
    constexpr uint32_t kNone = VK_SHADER_UNUSED_KHR;
    constexpr auto kGeneral = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
    constexpr auto kTriangles = VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR;
    PipelineShaders p;
    for (const ShaderCode& code : raygens)
        p.group(kGeneral, p.add(code, VK_SHADER_STAGE_RAYGEN_BIT_KHR), kNone, kNone);
    const uint32_t shadow_miss =
        p.add(LANTERN_SHADER(kSpv_RtShadow_rmiss), VK_SHADER_STAGE_MISS_BIT_KHR);
    const uint32_t shadow_any =
        p.add(LANTERN_SHADER(kSpv_RtShadow_rahit), VK_SHADER_STAGE_ANY_HIT_BIT_KHR);
    p.group(kGeneral, shadow_miss, kNone, kNone);
    if (hits == RayHits::Closest) {
        const uint32_t miss =
            p.add(LANTERN_SHADER(kSpv_RtClosest_rmiss), VK_SHADER_STAGE_MISS_BIT_KHR);
        const uint32_t chit =
            p.add(LANTERN_SHADER(kSpv_RtClosest_rchit), VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR);
        const uint32_t primary_any =
            p.add(LANTERN_SHADER(kSpv_RtPrimary_rahit), VK_SHADER_STAGE_ANY_HIT_BIT_KHR);
        p.group(kGeneral, miss, kNone, kNone);
        p.misses = 2;
        p.hit_groups = 3;
        p.group(kTriangles, kNone, kNone, shadow_any);
        p.group(kTriangles, kNone, chit, shadow_any);   // LANTERN_RT_HIT_ALPHA
        p.group(kTriangles, kNone, chit, primary_any);  // LANTERN_RT_HIT_PRIMARY
    } else {
        p.group(kTriangles, kNone, kNone, shadow_any);
    }
    return p;
}

}  // namespace

ShadowRayPipeline::ShadowRayPipeline(const vk::Device& device, VkPipelineLayout layout,
                                     VkPipelineCache cache, std::span<const ShaderCode> raygens,
                                     RayHits hits) {
    assert(device.rayPath() == vk::RayPath::Pipeline && !raygens.empty());
    const VkDevice dev = device.handle();
    const PipelineShaders p = describe(raygens, hits);
    std::vector<vk::Owned<VkShaderModule>> modules;
    std::vector<VkPipelineShaderStageCreateInfo> stages(p.codes.size());
    for (size_t i = 0; i < p.codes.size(); ++i) {
        modules.emplace_back(dev,
                             vk::createShaderModule(dev, p.codes[i].code, p.codes[i].size_bytes));
        stages[i] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
        stages[i].stage = p.kinds[i];
        stages[i].module = modules[i].get();
        stages[i].pName = "main";
    }
    VkRayTracingPipelineCreateInfoKHR info{VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR};
    info.stageCount = uint32_t(stages.size());
    info.pStages = stages.data();
    info.groupCount = uint32_t(p.groups.size());
    info.pGroups = p.groups.data();
    info.maxPipelineRayRecursionDepth = 1;  // only raygen shaders trace
    info.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    VK_CHECK(
        vkCreateRayTracingPipelinesKHR(dev, VK_NULL_HANDLE, cache, 1, &info, nullptr, &pipeline));
    m_pipeline = {dev, pipeline};
    writeSbt(device, uint32_t(raygens.size()), p.misses, p.hit_groups);
}

// The SBT: each raygen record in a region of its own (a raygen region's stride must equal its
// size), then the miss records in one region, then the hit group records in one region.
void ShadowRayPipeline::writeSbt(const vk::Device& device, uint32_t raygens, uint32_t misses,
                                 uint32_t hit_groups) {
    const VkDevice dev = device.handle();
    const uint32_t count = raygens + misses + hit_groups;
    const auto& limits = device.info();
    const VkDeviceSize handle = limits.sbt_handle_size;
    const VkDeviceSize stride = alignUp(handle, limits.sbt_handle_alignment);
    const VkDeviceSize base = std::max<VkDeviceSize>(limits.sbt_base_alignment, 1);
    const VkDeviceSize region = alignUp(stride, base);  // one raygen record
    const VkDeviceSize miss_bytes = alignUp(stride * misses, base);
    const VkDeviceSize hit_bytes = alignUp(stride * hit_groups, base);
    std::vector<uint8_t> handles(handle * count);
    VK_CHECK(vkGetRayTracingShaderGroupHandlesKHR(dev, m_pipeline.get(), 0, count, handles.size(),
                                                  handles.data()));
    m_sbt = vk::Buffer(device, {region * raygens + miss_bytes + hit_bytes + base,
                                VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR |
                                    VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                                vk::MemoryUse::Upload});
    const VkDeviceAddress address = m_sbt.deviceAddress();
    const VkDeviceAddress first = alignUp(address, base);
    auto* bytes = static_cast<uint8_t*>(m_sbt.mapped()) + (first - address);
    const VkDeviceSize miss_at = region * raygens, hit_at = miss_at + miss_bytes;
    for (uint32_t g = 0; g < count; ++g) {
        const VkDeviceSize at = g < raygens            ? g * region
                                : g < raygens + misses ? miss_at + (g - raygens) * stride
                                                       : hit_at + (g - raygens - misses) * stride;
        std::memcpy(bytes + at, &handles[g * handle], handle);
    }
    for (uint32_t g = 0; g < raygens; ++g) m_raygen.push_back({first + g * region, region, region});
    m_miss = {first + miss_at, stride, stride * misses};
    m_hit = {first + hit_at, stride, stride * hit_groups};
}

void ShadowRayPipeline::trace(VkCommandBuffer cmd, uint32_t raygen, uint32_t width,
                              uint32_t height) const {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, m_pipeline.get());
    vkCmdTraceRaysKHR(cmd, &m_raygen.at(raygen), &m_miss, &m_hit, &m_callable, width, height, 1);
}

}  // namespace lantern::render
