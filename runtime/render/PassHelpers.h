// Small helpers shared by the renderer's .cpp files: set layouts and sets, attachments and
// the begin of a dynamic-rendering pass over the top-left of its targets. Renderer-internal.
#pragma once

#include <span>

#include "vk/VkApi.h"
#include "vk/VkCheck.h"

namespace lantern::render {

// A descriptor set layout of `bindings`; with `flags` (one per binding, e.g. PARTIALLY_BOUND
// for arrays of which a frame writes only the views it has) chained in.
inline VkDescriptorSetLayout createSetLayout(VkDevice dev,
                                             std::span<const VkDescriptorSetLayoutBinding> bindings,
                                             std::span<const VkDescriptorBindingFlags> flags = {}) {
    VkDescriptorSetLayoutBindingFlagsCreateInfo flag_info{
        VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_BINDING_FLAGS_CREATE_INFO};
    flag_info.bindingCount = static_cast<uint32_t>(flags.size());
    flag_info.pBindingFlags = flags.data();
    VkDescriptorSetLayoutCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                         flags.empty() ? nullptr : &flag_info};
    info.bindingCount = static_cast<uint32_t>(bindings.size());
    info.pBindings = bindings.data();
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorSetLayout(dev, &info, nullptr, &layout));
    return layout;
}

// A pipeline layout of `sets` (in set order) and one push-constant range.
inline VkPipelineLayout createPipelineLayout(VkDevice dev,
                                             std::span<const VkDescriptorSetLayout> sets,
                                             const VkPushConstantRange& push) {
    VkPipelineLayoutCreateInfo info{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    info.setLayoutCount = static_cast<uint32_t>(sets.size());
    info.pSetLayouts = sets.data();
    info.pushConstantRangeCount = 1;
    info.pPushConstantRanges = &push;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VK_CHECK(vkCreatePipelineLayout(dev, &info, nullptr, &layout));
    return layout;
}

// A pool of `max_sets` sets holding `sizes` descriptors in all.
inline VkDescriptorPool createPool(VkDevice dev, uint32_t max_sets,
                                   std::span<const VkDescriptorPoolSize> sizes) {
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = max_sets;
    info.poolSizeCount = static_cast<uint32_t>(sizes.size());
    info.pPoolSizes = sizes.data();
    VkDescriptorPool pool = VK_NULL_HANDLE;
    VK_CHECK(vkCreateDescriptorPool(dev, &info, nullptr, &pool));
    return pool;
}

// One set of `layout` from `pool` (the passes' per-frame-slot sets).
inline VkDescriptorSet allocateSet(VkDevice dev, VkDescriptorPool pool,
                                   VkDescriptorSetLayout layout) {
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = pool;
    alloc.descriptorSetCount = 1;
    alloc.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    VK_CHECK(vkAllocateDescriptorSets(dev, &alloc, &set));
    return set;
}

// The pNext of a write of one acceleration structure; `tlas` must outlive the update.
inline VkWriteDescriptorSetAccelerationStructureKHR tlasWrite(
    const VkAccelerationStructureKHR& tlas) {
    VkWriteDescriptorSetAccelerationStructureKHR as{
        VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR};
    as.accelerationStructureCount = 1;
    as.pAccelerationStructures = &tlas;
    return as;
}

inline void setViewport(VkCommandBuffer cmd, uint32_t width, uint32_t height) {
    const VkViewport viewport{0.0f, 0.0f, float(width), float(height), 0.0f, 1.0f};
    const VkRect2D scissor{{0, 0}, {width, height}};
    vkCmdSetViewport(cmd, 0, 1, &viewport);
    vkCmdSetScissor(cmd, 0, 1, &scissor);
}

inline VkRenderingAttachmentInfo attachment(VkImageView view, VkImageLayout layout,
                                            VkClearValue clear, bool store = true,
                                            bool load = false) {
    VkRenderingAttachmentInfo a{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    a.imageView = view;
    a.imageLayout = layout;
    a.loadOp = load ? VK_ATTACHMENT_LOAD_OP_LOAD : VK_ATTACHMENT_LOAD_OP_CLEAR;
    a.storeOp = store ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_DONT_CARE;
    a.clearValue = clear;
    return a;
}

// Begins dynamic rendering over `area` of the targets (the viewport covers the whole
// `width` x `height`), with no culling until a draw asks for it.
inline void beginPass(VkCommandBuffer cmd, uint32_t width, uint32_t height,
                      const VkRenderingAttachmentInfo* color, uint32_t color_count,
                      const VkRenderingAttachmentInfo* depth, VkRect2D area) {
    VkRenderingInfo info{VK_STRUCTURE_TYPE_RENDERING_INFO};
    info.renderArea = area;
    info.layerCount = 1;
    info.colorAttachmentCount = color != nullptr ? color_count : 0;
    info.pColorAttachments = color;
    info.pDepthAttachment = depth;
    vkCmdBeginRendering(cmd, &info);
    setViewport(cmd, width, height);
    vkCmdSetScissor(cmd, 0, 1, &area);
    vkCmdSetCullMode(cmd, VK_CULL_MODE_NONE);
}

inline void beginPass(VkCommandBuffer cmd, uint32_t width, uint32_t height,
                      const VkRenderingAttachmentInfo* color, uint32_t color_count,
                      const VkRenderingAttachmentInfo* depth) {
    beginPass(cmd, width, height, color, color_count, depth, VkRect2D{{0, 0}, {width, height}});
}

}  // namespace lantern::render
