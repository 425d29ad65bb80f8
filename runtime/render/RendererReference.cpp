// Renderer, the reference (RenderToggles::reference, ReferencePass) in place of the deferred
// lighting pass, and the HDR readback (RendererDesc::debug_hdr_readback) that the reference
// cache and relMSE read.
#include <algorithm>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "render/Renderer.h"
#include "shared/Gpu.h"
#include "vk/Barriers.h"

namespace lantern::render {

namespace {

constexpr VkDeviceSize kHdrTexelBytes = 8;  // RGBA16F

}  // namespace

// On a device with a ray path (ray query or RT pipeline) whose lighting passes are compute:
// the shader writes hdr as a storage image, as DeferredLighting.comp does.
void Renderer::createReference() {
    if (m_device.rayPath() == vk::RayPath::None || !m_compute_passes || !m_rt_scene) return;
    ReferencePassDesc desc;
    desc.scene_layout = m_scene_layout.get();
    desc.gbuffer_layout = m_gbuffer_layout.get();
    desc.hdr_layout = m_storage_layout.get();
    desc.cache = m_desc.pipeline_cache;
    for (uint32_t s = 0; s < kFramesInFlight; ++s) desc.tlas.push_back(m_rt_scene->tlas(s));
    desc.geometries = m_rt_scene->geometryTable();
    desc.indices = m_scene.indices().handle();
    desc.vertices = m_scene.vertices().handle();
    desc.triangles = m_emissive.handle();
    desc.triangle_count = uint32_t(m_lighting.emissive_triangles.size());
    m_reference = std::make_unique<ReferencePass>(m_device, desc);
}

// hdr is GENERAL for compute here (recordGbufferBarriers), as for the lighting pass; the
// blended draws' barrier that follows (drawBlended) orders them after this dispatch.
void Renderer::recordReference(VkCommandBuffer cmd, const FrameSlot& slot, uint32_t view,
                               const ViewRequest& r) {
    const uint32_t flags = m_toggles.reference_no_visibility ? LANTERN_REFERENCE_NO_VISIBILITY : 0u;
    m_reference->record(cmd, uint32_t(slot.frame % m_frames_in_flight), slot.set, m_gbuffer_set,
                        m_targets[view].hdr_storage, view, r.width, r.height, flags,
                        std::max(m_toggles.reference_spp, 1u), uint32_t(slot.frame));
}

// After tonemap read hdr: a copy into the slot's readback buffer; hdr stays a copy source
// (the next frame's G-buffer pass discards it, its barrier waits for the copy).
void Renderer::recordHdrReadback(VkCommandBuffer cmd, FrameSlot& slot, uint32_t v,
                                 const ViewRequest& r) {
    if (!r.read_hdr || slot.hdr_readback.handle() == VK_NULL_HANDLE) return;
    const vk::Image& hdr = m_targets[v].hdr;
    vk::ImageTransition t;
    t.image = hdr.handle();
    t.range = hdr.range();
    t.src_stage = passStage();
    t.src_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    t.old_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    t.dst_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
    t.dst_access = VK_ACCESS_2_TRANSFER_READ_BIT;
    t.new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    vk::transition(cmd, t);
    VkBufferImageCopy region{};
    region.bufferOffset = VkDeviceSize(v) * m_desc.max_width * m_desc.max_height * kHdrTexelBytes;
    region.bufferRowLength = r.width;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {r.width, r.height, 1};
    vkCmdCopyImageToBuffer(cmd, hdr.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           slot.hdr_readback.handle(), 1, &region);
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

void Renderer::collectHdr(const FrameSlot& slot, CompletedFrame& done) const {
    if (slot.hdr_readback.handle() == VK_NULL_HANDLE) return;
    slot.hdr_readback.invalidate();
    const auto* base = static_cast<const uint8_t*>(slot.hdr_readback.mapped());
    for (uint32_t v = 0; v < slot.requests.size(); ++v) {
        const ViewRequest& r = slot.requests[v];
        if (!r.read_hdr) continue;
        HdrImage image{v, r.view_id, r.width, r.height, {}};
        const uint8_t* texels =
            base + VkDeviceSize(v) * m_desc.max_width * m_desc.max_height * kHdrTexelBytes;
        image.texels.resize(size_t(r.width) * r.height);
        for (size_t i = 0; i < image.texels.size(); ++i) {
            uint64_t packed = 0;
            std::memcpy(&packed, texels + i * kHdrTexelBytes, sizeof(packed));
            image.texels[i] = glm::unpackHalf4x16(packed);
        }
        done.hdr.push_back(std::move(image));
    }
}

}  // namespace lantern::render
