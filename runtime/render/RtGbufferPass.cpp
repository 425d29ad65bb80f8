#include "render/RtGbufferPass.h"

#include <cassert>

#include "render/PassHelpers.h"
#include "shared/Gpu.h"
#include "spv/Fullscreen.vert.h"
#include "spv/RtGbuffer.frag.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

constexpr uint32_t kBindings = 5;  // set 2: TLAS, geometries, indices, vertices, instance map
constexpr uint32_t kBindingNumbers[kBindings] = {0, 2, 3, 4, 5};

}  // namespace

RtGbufferPass::RtGbufferPass(const vk::Device& device, const RtGbufferPassDesc& desc)
    : m_device(device) {
    assert(device.rayPath() == vk::RayPath::Query);
    const VkDevice dev = device.handle();
    const VkShaderStageFlags fs = VK_SHADER_STAGE_FRAGMENT_BIT;
    VkDescriptorSetLayoutBinding bindings[kBindings];
    for (uint32_t b = 0; b < kBindings; ++b)
        bindings[b] = {kBindingNumbers[b],
                       b == 0 ? VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR
                              : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                       1, fs, nullptr};
    m_layout = {dev, createSetLayout(dev, bindings)};

    const VkDescriptorSetLayout sets[3] = {desc.scene_layout, desc.gbuffer_layout, m_layout.get()};
    // The scene layout's push range, so set 0 stays compatible with the scene draws' layout.
    const VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0,
                                   sizeof(gpu::DrawPush)};
    const VkPipelineLayout pipeline_layout = createPipelineLayout(dev, sets, push);
    m_pipeline_layout = {dev, pipeline_layout};

    GraphicsPipelineDesc p;
    p.layout = pipeline_layout;
    p.cache = desc.cache;
    p.vertex = LANTERN_SHADER(kSpv_Fullscreen_vert);
    p.fragment = LANTERN_SHADER(kSpv_RtGbuffer_frag);
    p.scene_vertices = false;
    p.color_formats = desc.color_formats;
    p.depth_format = desc.depth_format;
    p.depth_compare = VK_COMPARE_OP_ALWAYS;  // the shader's gl_FragDepth is the hit's
    m_pipeline = createGraphicsPipeline(dev, p);

    const uint32_t slots = uint32_t(desc.tlas.size());
    const VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, slots},
                                           {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4 * slots}};
    const VkDescriptorPool pool_handle = createPool(dev, slots, sizes);
    m_pool = {dev, pool_handle};
    for (uint32_t s = 0; s < slots; ++s) {
        const VkDescriptorSet set = allocateSet(dev, pool_handle, m_layout.get());
        m_sets.push_back(set);
        const VkWriteDescriptorSetAccelerationStructureKHR as = tlasWrite(desc.tlas[s]);
        const VkDescriptorBufferInfo buffers[4] = {{desc.geometries, 0, VK_WHOLE_SIZE},
                                                   {desc.indices, 0, VK_WHOLE_SIZE},
                                                   {desc.vertices, 0, VK_WHOLE_SIZE},
                                                   {desc.scene_instances[s], 0, VK_WHOLE_SIZE}};
        VkWriteDescriptorSet w[kBindings];
        for (uint32_t b = 0; b < kBindings; ++b) {
            w[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            w[b].dstSet = set;
            w[b].dstBinding = kBindingNumbers[b];
            w[b].descriptorCount = 1;
            w[b].descriptorType = bindings[b].descriptorType;
            if (b == 0)
                w[b].pNext = &as;
            else
                w[b].pBufferInfo = &buffers[b - 1];
        }
        vkUpdateDescriptorSets(dev, kBindings, w, 0, nullptr);
    }
}

void RtGbufferPass::record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                           uint32_t view) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline.get());
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline_layout.get(), 0, 1,
                            &scene_set, 0, nullptr);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_pipeline_layout.get(), 2, 1,
                            &m_sets[slot], 0, nullptr);
    const gpu::DrawPush push{0, 0, view, 0};
    vkCmdPushConstants(cmd, m_pipeline_layout.get(),
                       VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push),
                       &push);
    vkCmdSetCullMode(cmd, VK_CULL_MODE_NONE);
    vkCmdDraw(cmd, 3, 1, 0, 0);
}

}  // namespace lantern::render
