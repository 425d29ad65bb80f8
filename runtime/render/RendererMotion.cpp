// Renderer, motion vectors (RenderToggles::motion_vectors): the history MotionHistory keeps
// goes into the frame's buffers (each view's previous camera, each instance's previous
// world matrix), the G-buffer pass writes the motion target (shaders/Gbuffer.glsl), and
// tests may read a view's target back (RendererDesc::debug_motion_readback).
#include <algorithm>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "render/Renderer.h"
#include "shared/Gpu.h"
#include "vk/Barriers.h"

namespace lantern::render {

namespace {

constexpr VkDeviceSize kMotionTexelBytes = 8;  // RGBA16F

}  // namespace

// Previous world matrices of this frame's dynamic instances, after the static ones
// (which were written once: they never move).
void Renderer::writeMotionData(FrameSlot& slot, std::span<const DynamicInstance> dynamic) {
    m_instance_keys.clear();
    m_instance_worlds.clear();
    for (const DynamicInstance& d : dynamic) {
        m_instance_keys.push_back(d.key);
        m_instance_worlds.push_back(d.world);
    }
    const std::span<const glm::mat4> prev = m_history.instances(m_instance_keys, m_instance_worlds);
    if (prev.empty()) return;
    auto* out =
        static_cast<glm::mat4*>(slot.prev_worlds.mapped()) + m_scene.staticInstances().size();
    std::memcpy(out, prev.data(), prev.size_bytes());
}

gpu::LensGpu Renderer::lensOf(const FrameSlot& slot, const ViewRequest& r) const {
    gpu::LensGpu lens{LANTERN_LENS_PINHOLE, 0.0f, r.camera.znear, r.camera.zfar};
    if (slot.rt_primary && r.camera.lens.kind == LensKind::Fisheye) {
        lens.kind = LANTERN_LENS_FISHEYE;
        // The width spans fov_degrees: half a width at half the angle.
        lens.f = 0.5f / glm::radians(
                            0.5f * std::clamp(r.camera.lens.fov_degrees, 1.0f, kMaxFisheyeDegrees));
    }
    return lens;
}

// The view's camera the last time its id was drawn, and whether that was last frame.
void Renderer::viewMotion(const ViewRequest& request, gpu::ViewGpu& view) {
    const MotionHistory::ViewHistory h = m_history.view(
        request.view_id, view.view_proj, view.view,
        glm::vec4(float(view.lens.kind), view.lens.f, view.lens.near, view.lens.far));
    if (!h.known) return;
    view.prev_view_proj = h.view_proj;
    view.prev_view = h.view;
    view.prev_lens = {uint32_t(h.lens.x), h.lens.y, h.lens.z, h.lens.w};
    if (m_toggles.rt_primary_pinhole_motion) view.prev_lens.kind = LANTERN_LENS_PINHOLE;
    view.tiles.z = LANTERN_VIEW_HISTORY | (h.previous_frame ? LANTERN_VIEW_HISTORY_LAST_FRAME : 0u);
}

// After the G-buffer pass: the motion target becomes a texture for later passes, or, when
// a test asked, is copied into the slot's readback buffer (and stays a copy source; the
// next frame's pass discards it either way).
void Renderer::recordMotionDone(VkCommandBuffer cmd, FrameSlot& slot, uint32_t v,
                                const ViewRequest& r) {
    const vk::Image& motion = m_targets[v].motion;
    const bool copy = r.read_motion && slot.motion_readback.handle() != VK_NULL_HANDLE;
    vk::ImageTransition t;
    t.image = motion.handle();
    t.range = motion.range();
    t.src_stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    t.src_access = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    t.old_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    t.dst_stage = copy ? VK_PIPELINE_STAGE_2_COPY_BIT : m_gbuffer_readers;
    t.dst_access = copy ? VK_ACCESS_2_TRANSFER_READ_BIT : VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    t.new_layout =
        copy ? VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL : VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    vk::transition(cmd, t);
    if (!copy) return;
    VkBufferImageCopy region{};
    region.bufferOffset =
        VkDeviceSize(v) * m_desc.max_width * m_desc.max_height * kMotionTexelBytes;
    region.bufferRowLength = r.width;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {r.width, r.height, 1};
    vkCmdCopyImageToBuffer(cmd, motion.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           slot.motion_readback.handle(), 1, &region);
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

// Tests only: the views that asked, decoded from half floats.
void Renderer::collectMotion(const FrameSlot& slot, CompletedFrame& done) const {
    if (!slot.motion || slot.motion_readback.handle() == VK_NULL_HANDLE) return;
    slot.motion_readback.invalidate();
    const auto* base = static_cast<const uint8_t*>(slot.motion_readback.mapped());
    for (uint32_t v = 0; v < slot.requests.size(); ++v) {
        const ViewRequest& r = slot.requests[v];
        if (!r.read_motion) continue;
        MotionImage image{v, r.view_id, r.width, r.height, {}};
        const uint8_t* texels =
            base + VkDeviceSize(v) * m_desc.max_width * m_desc.max_height * kMotionTexelBytes;
        image.texels.resize(size_t(r.width) * r.height);
        for (size_t i = 0; i < image.texels.size(); ++i) {
            uint64_t packed = 0;
            std::memcpy(&packed, texels + i * kMotionTexelBytes, sizeof(packed));
            image.texels[i] = glm::unpackHalf4x16(packed);
        }
        done.motion.push_back(std::move(image));
    }
}

}  // namespace lantern::render
