#include "render/RtGbufferPass.h"

#include <cassert>

#include "render/PassHelpers.h"
#include "render/RtShadowPass.h"
#include "shared/Gpu.h"
#include "spv/Fullscreen.vert.h"
#include "spv/RtGbuffer.frag.h"
#include "spv/RtGbuffer.rgen.h"
#include "spv/RtGbufferCopy.frag.h"
#include "vk/Barriers.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

// Set 2: TLAS, geometries, indices, vertices, instance map; by RT pipeline the six staging
// images after them (bindings 6-11, RtGbuffer.rgen / RtGbufferCopy.frag).
constexpr uint32_t kBuffers = 4;
constexpr uint32_t kStaging = 6;
constexpr uint32_t kBindingNumbers[1 + kBuffers + kStaging] = {0, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
// Storable stand-ins of the G-buffer's formats (hdr, albedo, normals, material, motion, depth):
// the same where the attachment's is storable, linear RGBA32F for the sRGB albedo (exact: the
// attachment encodes it as the ray-query path's output is), R32F for D32 depth.
constexpr VkFormat kStagingFormats[kStaging] = {
    VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT,
    VK_FORMAT_R8G8B8A8_UNORM,      VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32_SFLOAT};
constexpr VkShaderStageFlags kScenePush = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;

}  // namespace

RtGbufferPass::RtGbufferPass(const vk::Device& device, const RtGbufferPassDesc& desc)
    : m_device(device), m_path(device.rayPath()) {
    assert(m_path != vk::RayPath::None);
    const VkDevice dev = device.handle();
    const bool rt = m_path == vk::RayPath::Pipeline;
    // By RT pipeline the raygen and any-hit shaders read the scene's buffers, the copy reads
    // the staging images in the fragment stage.
    const VkShaderStageFlags stages =
        VK_SHADER_STAGE_FRAGMENT_BIT | (rt ? RtShadowPass::shaderStages(m_path) : 0);
    const uint32_t count = 1 + kBuffers + (rt ? kStaging : 0);
    std::vector<VkDescriptorSetLayoutBinding> bindings(count);
    for (uint32_t b = 0; b < count; ++b)
        bindings[b] = {kBindingNumbers[b],
                       b == 0          ? VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR
                       : b <= kBuffers ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                                       : VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                       1, stages, nullptr};
    m_layout = {dev, createSetLayout(dev, bindings)};

    const VkDescriptorSetLayout sets[3] = {desc.scene_layout, desc.gbuffer_layout, m_layout.get()};
    // The scene layout's push range, so set 0 stays compatible with the scene draws' layout.
    const VkPushConstantRange push{kScenePush, 0, sizeof(gpu::DrawPush)};
    const VkPipelineLayout pipeline_layout = createPipelineLayout(dev, sets, push);
    m_pipeline_layout = {dev, pipeline_layout};

    GraphicsPipelineDesc p;
    p.layout = pipeline_layout;
    p.cache = desc.cache;
    p.vertex = LANTERN_SHADER(kSpv_Fullscreen_vert);
    p.fragment = rt ? LANTERN_SHADER(kSpv_RtGbufferCopy_frag) : LANTERN_SHADER(kSpv_RtGbuffer_frag);
    p.scene_vertices = false;
    p.color_formats = desc.color_formats;
    p.depth_format = desc.depth_format;
    p.depth_compare = VK_COMPARE_OP_ALWAYS;  // the shader's gl_FragDepth is the hit's
    m_pipeline = createGraphicsPipeline(dev, p);
    if (rt) {
        const VkPushConstantRange rt_push{RtShadowPass::shaderStages(m_path), 0,
                                          sizeof(gpu::DrawPush)};
        m_rt_layout = {dev, createPipelineLayout(dev, sets, rt_push)};
        const ShaderCode raygens[1] = {LANTERN_SHADER(kSpv_RtGbuffer_rgen)};
        m_rt = std::make_unique<ShadowRayPipeline>(m_device, m_rt_layout.get(), desc.cache, raygens,
                                                   RayHits::Closest);
        createStaging(desc);
    }
    writeSets(desc, bindings);
}

void RtGbufferPass::createStaging(const RtGbufferPassDesc& desc) {
    for (VkFormat f : kStagingFormats)
        m_staging.emplace_back(
            m_device, vk::ImageDesc{desc.max_width, desc.max_height, 1, f,
                                    VK_IMAGE_USAGE_STORAGE_BIT, VK_IMAGE_ASPECT_COLOR_BIT});
}

void RtGbufferPass::writeSets(const RtGbufferPassDesc& desc,
                              std::span<const VkDescriptorSetLayoutBinding> bindings) {
    const VkDevice dev = m_device.handle();
    const uint32_t slots = uint32_t(desc.tlas.size());
    const uint32_t count = uint32_t(bindings.size());
    const VkDescriptorPoolSize sizes[3] = {{VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, slots},
                                           {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kBuffers * slots},
                                           {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, kStaging * slots}};
    const VkDescriptorPool pool_handle =
        createPool(dev, slots, std::span(sizes, m_staging.empty() ? 2 : 3));
    m_pool = {dev, pool_handle};
    std::vector<VkDescriptorImageInfo> images;
    for (const vk::Image& i : m_staging)
        images.push_back({VK_NULL_HANDLE, i.view(), VK_IMAGE_LAYOUT_GENERAL});
    for (uint32_t s = 0; s < slots; ++s) {
        const VkDescriptorSet set = allocateSet(dev, pool_handle, m_layout.get());
        m_sets.push_back(set);
        const VkWriteDescriptorSetAccelerationStructureKHR as = tlasWrite(desc.tlas[s]);
        const VkDescriptorBufferInfo buffers[kBuffers] = {
            {desc.geometries, 0, VK_WHOLE_SIZE},
            {desc.indices, 0, VK_WHOLE_SIZE},
            {desc.vertices, 0, VK_WHOLE_SIZE},
            {desc.scene_instances[s], 0, VK_WHOLE_SIZE}};
        std::vector<VkWriteDescriptorSet> w(count);
        for (uint32_t b = 0; b < count; ++b) {
            w[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            w[b].dstSet = set;
            w[b].dstBinding = bindings[b].binding;
            w[b].descriptorCount = 1;
            w[b].descriptorType = bindings[b].descriptorType;
            if (b == 0)
                w[b].pNext = &as;
            else if (b <= kBuffers)
                w[b].pBufferInfo = &buffers[b - 1];
            else
                w[b].pImageInfo = &images[b - 1 - kBuffers];
        }
        vkUpdateDescriptorSets(dev, count, w.data(), 0, nullptr);
    }
}

void RtGbufferPass::trace(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                          uint32_t view, uint32_t width, uint32_t height) {
    if (!m_rt) return;
    constexpr VkPipelineStageFlags2 kRays = VK_PIPELINE_STAGE_2_RAY_TRACING_SHADER_BIT_KHR;
    constexpr VkPipelineStageFlags2 kCopy = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    if (!m_staging_ready) {
        std::vector<VkImageMemoryBarrier2> barriers;
        for (const vk::Image& i : m_staging) {
            vk::ImageTransition t;
            t.image = i.handle();
            t.range = i.range();
            t.dst_stage = kRays;
            t.dst_access = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
            t.new_layout = VK_IMAGE_LAYOUT_GENERAL;
            barriers.push_back(vk::toBarrier(t));
        }
        vk::imageBarriers(cmd, barriers.data(), uint32_t(barriers.size()));
        m_staging_ready = true;
    } else {  // the last copy (another view's, or last frame's) has read them
        vk::memoryBarrier(cmd, kCopy, VK_ACCESS_2_NONE, kRays,
                          VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    }
    // Set 1 (the G-buffer's textures) is not read: it is being written.
    const VkPipelineBindPoint bind = VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR;
    vkCmdBindDescriptorSets(cmd, bind, m_rt_layout.get(), 0, 1, &scene_set, 0, nullptr);
    vkCmdBindDescriptorSets(cmd, bind, m_rt_layout.get(), 2, 1, &m_sets[slot], 0, nullptr);
    const gpu::DrawPush push{0, 0, view, 0};
    vkCmdPushConstants(cmd, m_rt_layout.get(), RtShadowPass::shaderStages(m_path), 0, sizeof(push),
                       &push);
    m_rt->trace(cmd, 0, width, height);
    vk::memoryBarrier(cmd, kRays, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, kCopy,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
}

void RtGbufferPass::record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                           uint32_t view) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline.get());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline_layout.get(), 0, 1,
                            &scene_set, 0, nullptr);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline_layout.get(), 2, 1,
                            &m_sets[slot], 0, nullptr);
    const gpu::DrawPush push{0, 0, view, 0};
    vkCmdPushConstants(cmd, m_pipeline_layout.get(), kScenePush, 0, sizeof(push), &push);
    vkCmdSetCullMode(cmd, VK_CULL_MODE_NONE);
    vkCmdDraw(cmd, 3, 1, 0, 0);
}

}  // namespace lantern::render
