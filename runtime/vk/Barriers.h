// Small helpers for synchronization2 image barriers with explicit stages and access.
// Contract: stateless; record into a command buffer the caller owns.
#pragma once

#include "vk/VkApi.h"

namespace lantern::vk {

struct ImageTransition {
    VkImage image = VK_NULL_HANDLE;
    VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkPipelineStageFlags2 src_stage = VK_PIPELINE_STAGE_2_NONE;
    VkAccessFlags2 src_access = VK_ACCESS_2_NONE;
    VkImageLayout old_layout = VK_IMAGE_LAYOUT_UNDEFINED;
    VkPipelineStageFlags2 dst_stage = VK_PIPELINE_STAGE_2_NONE;
    VkAccessFlags2 dst_access = VK_ACCESS_2_NONE;
    VkImageLayout new_layout = VK_IMAGE_LAYOUT_UNDEFINED;
};

inline VkImageMemoryBarrier2 toBarrier(const ImageTransition& t) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = t.src_stage;
    b.srcAccessMask = t.src_access;
    b.dstStageMask = t.dst_stage;
    b.dstAccessMask = t.dst_access;
    b.oldLayout = t.old_layout;
    b.newLayout = t.new_layout;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = t.image;
    b.subresourceRange = t.range;
    return b;
}

inline void imageBarriers(VkCommandBuffer cmd, const VkImageMemoryBarrier2* barriers,
                          uint32_t count) {
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.imageMemoryBarrierCount = count;
    dep.pImageMemoryBarriers = barriers;
    vkCmdPipelineBarrier2(cmd, &dep);
}

inline void transition(VkCommandBuffer cmd, const ImageTransition& t) {
    const VkImageMemoryBarrier2 b = toBarrier(t);
    imageBarriers(cmd, &b, 1);
}

inline void memoryBarrier(VkCommandBuffer cmd, VkPipelineStageFlags2 src_stage,
                          VkAccessFlags2 src_access, VkPipelineStageFlags2 dst_stage,
                          VkAccessFlags2 dst_access) {
    VkMemoryBarrier2 b{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    b.srcStageMask = src_stage;
    b.srcAccessMask = src_access;
    b.dstStageMask = dst_stage;
    b.dstAccessMask = dst_access;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &b;
    vkCmdPipelineBarrier2(cmd, &dep);
}

}  // namespace lantern::vk
