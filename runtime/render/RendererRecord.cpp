// Renderer, command recording: shadow map once, then per view G-buffer → lighting →
// blended (RendererDeferred.cpp) → tonemap → copy into the view's readback ring slot.
#include <algorithm>
#include <chrono>

#include "render/FrameQueries.h"
#include "render/PassHelpers.h"
#include "render/Renderer.h"
#include "render/SceneGpu.h"
#include "shared/Gpu.h"
#include "vk/Barriers.h"
#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::render {

void Renderer::record(FrameSlot& slot, std::span<const ViewRequest> views,
                      const FrameContent& content) {
    slot.fenced = m_pass_timing == PassTiming::Fences;
    slot.fence_stamps.assign(m_queries_per_frame, 0);
    beginRecording(slot);
    const VkCommandBuffer cmd = slot.cmd;
    vkCmdResetQueryPool(cmd, slot.queries.get(), 0, m_queries_per_frame);
    recordClusters(cmd, slot);
    recordTlas(cmd, slot, content);
    recordShadow(cmd, slot);
    for (uint32_t v = 0; v < views.size(); ++v) {
        recordView(cmd, slot, v, views[v]);
        recordTonemap(cmd, slot, v, views[v]);
        recordHdrReadback(cmd, slot, v, views[v]);
        recordReadback(cmd, slot, v, views[v]);
    }
    if (content.present != nullptr) recordPresent(cmd, views, *content.present);
    VK_CHECK(vkEndCommandBuffer(cmd));
}

void Renderer::beginRecording(FrameSlot& slot) {
    VK_CHECK(vkResetCommandPool(m_device.handle(), slot.pool.get(), 0));
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(slot.cmd, &begin));
    bindFrameState(slot.cmd, slot);
}

// What every graphics pass of the frame takes as bound: the scene set, vertices, indices.
void Renderer::bindFrameState(VkCommandBuffer cmd, FrameSlot& slot) {
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_scene_pipeline_layout.get(), 0,
                            1, &slot.set, 0, nullptr);
    const VkDeviceSize offset = 0;
    const VkBuffer vertices = m_scene.vertexBuffer();
    vkCmdBindVertexBuffers(cmd, 0, 1, &vertices, &offset);
    vkCmdBindIndexBuffer(cmd, m_scene.indexBuffer(), 0, VK_INDEX_TYPE_UINT32);
    m_cull = VK_CULL_MODE_FLAG_BITS_MAX_ENUM;
}

// Timestamps: a query. Fences: what was recorded since the last mark is submitted alone and
// waited for, the steady clock read, and recording goes on in the same command buffer
// (reset with its pool: it has completed) with the frame's state bound again. Every mark is
// outside a rendering pass, and the next pass binds its own pipeline.
void Renderer::mark(VkCommandBuffer cmd, FrameSlot& slot, VkPipelineStageFlags2 stage,
                    uint32_t query) {
    if (!slot.fenced) {
        vkCmdWriteTimestamp2(cmd, stage, slot.queries.get(), query);
        return;
    }
    VK_CHECK(vkEndCommandBuffer(cmd));
    VkCommandBufferSubmitInfo cmd_info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cmd_info.commandBuffer = cmd;
    VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    submit.commandBufferInfoCount = 1;
    submit.pCommandBufferInfos = &cmd_info;
    const VkFence fence = slot.fence.get();
    VK_CHECK(vkQueueSubmit2(m_device.queue(), 1, &submit, fence));
    VK_CHECK(vkWaitForFences(m_device.handle(), 1, &fence, VK_TRUE, UINT64_MAX));
    slot.fence_stamps[query] = uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                            std::chrono::steady_clock::now().time_since_epoch())
                                            .count());
    VK_CHECK(vkResetFences(m_device.handle(), 1, &fence));
    beginRecording(slot);
}

// Once, the masks into the one layout they keep; then, at rt-shadows, this frame's TLAS
// from every instance that casts a shadow, shared by all views.
void Renderer::recordTlas(VkCommandBuffer cmd, FrameSlot& slot, const FrameContent& content) {
    if (!m_masks_ready) {
        std::vector<VkImageMemoryBarrier2> barriers;
        for (const ViewTargets& t : m_targets) {
            vk::ImageTransition mask;
            mask.image = t.shadow_mask.handle();
            mask.range = t.shadow_mask.range();
            mask.dst_stage = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT | m_gbuffer_readers;
            mask.dst_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
            mask.new_layout = VK_IMAGE_LAYOUT_GENERAL;
            barriers.push_back(vk::toBarrier(mask));
            mask.image = t.restir.handle();
            mask.range = t.restir.range();
            barriers.push_back(vk::toBarrier(mask));
            mask.image = t.restir_gi.handle();
            mask.range = t.restir_gi.range();
            barriers.push_back(vk::toBarrier(mask));
        }
        vk::imageBarriers(cmd, barriers.data(), uint32_t(barriers.size()));
        m_masks_ready = true;
    }
    mark(cmd, slot, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, kTlasBegin);
    slot.rt_shadows = rtOn() && !referenceOn();
    if (slot.rt_shadows) ++(slot.restir ? m_restir_frames : m_rt_frames);
    if (rtOn() || referenceOn()) {  // the reference traces the same TLAS
        const auto dynamic = content.instances.first(
            std::min<size_t>(content.instances.size(), m_desc.max_dynamic_instances));
        const VkPipelineStageFlags2 readers =
            m_rt_pass->stage() | (referenceOn() ? m_reference->stage() : 0) |
            (slot.rt_primary ? VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT : 0);
        m_rt_scene->recordBuild(cmd, uint32_t(slot.frame % m_frames_in_flight), dynamic, readers,
                                slot.rt_primary);
    }
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, kTlasEnd);
}

void Renderer::issue(VkCommandBuffer cmd, const DrawItem& d, uint32_t view, bool cull_back_faces) {
    const VkCullModeFlags want =
        cull_back_faces && !d.double_sided ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE;
    if (want != m_cull) vkCmdSetCullMode(cmd, m_cull = want);
    const gpu::DrawPush push{d.instance, d.material, view, 0};
    vkCmdPushConstants(cmd, m_scene_pipeline_layout.get(),
                       VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push),
                       &push);
    vkCmdDrawIndexed(cmd, d.index_count, 1, d.first_index, d.vertex_offset, 0);
}

void Renderer::recordTonemap(VkCommandBuffer cmd, FrameSlot& slot, uint32_t v,
                             const ViewRequest& r) {
    const ViewTargets& target = m_targets[v];
    mark(cmd, slot, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, viewQuery(v, kTonemapBegin));
    vk::ImageTransition ldr;
    ldr.image = target.ldr.handle();
    ldr.range = target.ldr.range();
    ldr.src_stage = VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT;  // last frame's
    if (m_compute_passes) {
        ldr.dst_stage = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
        ldr.dst_access = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
        ldr.new_layout = VK_IMAGE_LAYOUT_GENERAL;
    } else {
        ldr.dst_stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        ldr.dst_access = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
        ldr.new_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    }
    vk::transition(cmd, ldr);
    if (!m_compute_passes) {
        const VkRenderingAttachmentInfo color =
            attachment(target.ldr.view(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VkClearValue{});
        beginPass(cmd, r.width, r.height, &color, 1, nullptr);
    }
    const VkPipelineBindPoint point = passBindPoint();
    vkCmdBindPipeline(cmd, point, m_tonemap_pipeline.get());
    const VkDescriptorSet sets[2] = {slot.tonemap_set, target.ldr_storage};
    vkCmdBindDescriptorSets(cmd, point, m_tonemap_pipeline_layout.get(), 0,
                            m_compute_passes ? 2 : 1, sets, 0, nullptr);
    struct {
        uint32_t rect[4];
        float params[4];
    } push{{v, slot.hud_scale[v] * std::max(1u, r.height / 180u), r.width, r.height},
           {m_desc.exposure, 0, 0, 0}};
    vkCmdPushConstants(cmd, m_tonemap_pipeline_layout.get(), passShaderStage(), 0, sizeof(push),
                       &push);
    if (m_compute_passes) {
        const uint32_t g = LANTERN_PASS_GROUP;
        vkCmdDispatch(cmd, (r.width + g - 1) / g, (r.height + g - 1) / g, 1);
    } else {
        vkCmdDraw(cmd, 3, 1, 0, 0);
        vkCmdEndRendering(cmd);
        // The scene set is bound again for the next view's draws.
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_scene_pipeline_layout.get(),
                                0, 1, &slot.set, 0, nullptr);
    }
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, viewQuery(v, kTonemapEnd));
}

void Renderer::recordReadback(VkCommandBuffer cmd, FrameSlot& slot, uint32_t v,
                              const ViewRequest& r) {
    const ViewTargets& target = m_targets[v];
    mark(cmd, slot, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, viewQuery(v, kReadbackBegin));
    vk::ImageTransition ldr;
    ldr.image = target.ldr.handle();
    ldr.range = target.ldr.range();
    if (m_compute_passes) {
        ldr.src_stage = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
        ldr.src_access = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
        ldr.old_layout = VK_IMAGE_LAYOUT_GENERAL;
    } else {
        ldr.src_stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        ldr.src_access = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
        ldr.old_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    }
    ldr.dst_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
    ldr.dst_access = VK_ACCESS_2_TRANSFER_READ_BIT;
    ldr.new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    vk::transition(cmd, ldr);
    if (r.readback) {
        const vk::Buffer& buffer = target.readback[slot.frame % m_desc.readback_ring];
        VkBufferImageCopy copy{};
        copy.bufferRowLength = r.width;  // tightly packed rows of this view's size
        copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        copy.imageExtent = {r.width, r.height, 1};
        vkCmdCopyImageToBuffer(cmd, target.ldr.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                               buffer.handle(), 1, &copy);
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    }
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, viewQuery(v, kReadbackEnd));
}

void Renderer::recordPresent(VkCommandBuffer cmd, std::span<const ViewRequest> views,
                             const PresentTarget& target) {
    vk::ImageTransition t;
    t.image = target.image;
    t.src_stage = VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT;  // ordered after the acquire wait
    t.dst_stage = VK_PIPELINE_STAGE_2_CLEAR_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT;
    t.dst_access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    t.new_layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    vk::transition(cmd, t);
    // Borders between views (odd sizes, 3 players) stay black.
    const VkClearColorValue black{{0.0f, 0.0f, 0.0f, 1.0f}};
    vkCmdClearColorImage(cmd, target.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &black, 1,
                         &t.range);
    t.src_stage = VK_PIPELINE_STAGE_2_CLEAR_BIT;
    t.src_access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    t.old_layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    t.dst_stage = VK_PIPELINE_STAGE_2_BLIT_BIT;
    vk::transition(cmd, t);
    for (uint32_t v = 0; v < views.size(); ++v) {
        const VkRect2D& r = target.rects[v];
        if (r.extent.width == 0 || r.extent.height == 0) continue;
        VkImageBlit blit{};
        blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.srcOffsets[1] = {int32_t(views[v].width), int32_t(views[v].height), 1};
        blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        blit.dstOffsets[0] = {r.offset.x, r.offset.y, 0};
        blit.dstOffsets[1] = {r.offset.x + int32_t(r.extent.width),
                              r.offset.y + int32_t(r.extent.height), 1};
        vkCmdBlitImage(cmd, m_targets[v].ldr.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                       target.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit,
                       VK_FILTER_LINEAR);
    }
    t.src_stage = VK_PIPELINE_STAGE_2_BLIT_BIT;
    t.src_access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    t.dst_stage = VK_PIPELINE_STAGE_2_NONE;  // the present waits on the semaphore
    t.dst_access = VK_ACCESS_2_NONE;
    t.new_layout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
    vk::transition(cmd, t);
}

}  // namespace lantern::render
