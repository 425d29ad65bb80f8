// Renderer, one view: the G-buffer in one pass, then the deferred lighting pass (sky
// where nothing was drawn) and the blended surfaces in a second one.
//   pass 1: opaque draws front to back, then masked ones: emissive into hdr, albedo,
//           normals, material, depth, and on motion-vector frames motion. (A depth
//           pre-pass was measured slower on lavapipe: its second geometry pass costs more
//           than the overdraw it saves.)
//   then:   the lighting pass adds light onto hdr, reading depth and the G-buffer as
//           textures: compute on GPUs, a full-screen triangle on CPU devices (PassKind);
//   pass 2: blended draws onto hdr, tested against the same depth, read-only
#include "render/FrameQueries.h"
#include "render/PassHelpers.h"
#include "render/Renderer.h"
#include "vk/Barriers.h"
#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

constexpr VkPipelineStageFlags2 kDepthStages =
    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;

vk::ImageTransition toAttachment(const vk::Image& image, VkPipelineStageFlags2 last_reader) {
    vk::ImageTransition t;
    t.image = image.handle();
    t.range = image.range();
    t.src_stage = last_reader;  // the previous frame's readers of this target
    t.dst_stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    t.dst_access = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT;
    t.new_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    return t;
}

vk::ImageTransition toSampled(const vk::Image& image, VkPipelineStageFlags2 readers) {
    vk::ImageTransition t;
    t.image = image.handle();
    t.range = image.range();
    t.src_stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    t.src_access = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    t.old_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    t.dst_stage = readers;
    t.dst_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    t.new_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    return t;
}

// The view's shadow mask between its writer (the shadow rays) and its reader (lighting).
void maskBarrier(VkCommandBuffer cmd, const vk::Image& mask, VkPipelineStageFlags2 src,
                 VkAccessFlags2 src_access, VkPipelineStageFlags2 dst, VkAccessFlags2 dst_access) {
    vk::ImageTransition t;
    t.image = mask.handle();
    t.range = mask.range();
    t.src_stage = src;
    t.src_access = src_access;
    t.old_layout = VK_IMAGE_LAYOUT_GENERAL;
    t.dst_stage = dst;
    t.dst_access = dst_access;
    t.new_layout = VK_IMAGE_LAYOUT_GENERAL;
    vk::transition(cmd, t);
}

// A pass that adds onto hdr (loaded and kept), tested against the G-buffer's depth
// (read-only): the lighting triangle and the blended draws.
void beginHdrPass(VkCommandBuffer cmd, const vk::Image& hdr, const vk::Image& depth, uint32_t width,
                  uint32_t height) {
    const VkClearValue zero{};
    const VkRenderingAttachmentInfo color =
        attachment(hdr.view(), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, zero, true, true);
    const VkRenderingAttachmentInfo depth_read =
        attachment(depth.view(), VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL, zero, false, true);
    beginPass(cmd, width, height, &color, 1, &depth_read);
}

}  // namespace

void Renderer::createGbufferLayout() {
    const VkDevice dev = m_device.handle();
    // depth, albedo, normals, material, shadow mask, ReSTIR image, GI image; the shadow rays
    // read depth and normals, restir-di's passes and the reference the first four (compute, or
    // ray generation shaders on the RT-pipeline path).
    VkDescriptorSetLayoutBinding bindings[7];
    VkDescriptorBindingFlags flags[7];
    for (uint32_t b = 0; b < 7; ++b) {
        const VkShaderStageFlags rays = b < 4 ? m_rt_stages : 0;
        bindings[b] = {b, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, LANTERN_MAX_VIEWS,
                       VK_SHADER_STAGE_COMPUTE_BIT | VK_SHADER_STAGE_FRAGMENT_BIT | rays, nullptr};
        flags[b] = VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT;  // only the views we have
    }
    m_gbuffer_layout = {dev, createSetLayout(dev, bindings, flags)};

    const VkDescriptorSetLayout sets[3] = {m_scene_layout.get(), m_gbuffer_layout.get(),
                                           m_storage_layout.get()};
    const VkPushConstantRange push{lightingPushStages(), 0, sizeof(gpu::DrawPush)};
    const VkPipelineLayout pipeline_layout = createPipelineLayout(dev, sets, push);
    m_lighting_pipeline_layout = {dev, pipeline_layout};
}

// One set for every frame: the G-buffer images are per view, not per frame slot (a frame
// waits for the previous one's reads before it writes them again).
void Renderer::writeGbufferSet() {
    VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    alloc.descriptorPool = m_pool.get();
    alloc.descriptorSetCount = 1;
    const VkDescriptorSetLayout layout = m_gbuffer_layout.get();
    alloc.pSetLayouts = &layout;
    VK_CHECK(vkAllocateDescriptorSets(m_device.handle(), &alloc, &m_gbuffer_set));
    std::vector<VkDescriptorImageInfo> images[7];
    for (const ViewTargets& t : m_targets) {
        const VkSampler s = m_nearest_clamp.handle();
        images[0].push_back({s, t.depth.view(), VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL});
        images[1].push_back({s, t.albedo.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
        images[2].push_back({s, t.normals.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
        images[3].push_back({s, t.material.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
        images[4].push_back({s, t.shadow_mask.view(), VK_IMAGE_LAYOUT_GENERAL});
        images[5].push_back({s, t.restir.view(), VK_IMAGE_LAYOUT_GENERAL});
        images[6].push_back({s, t.restir_gi.view(), VK_IMAGE_LAYOUT_GENERAL});
    }
    VkWriteDescriptorSet w[7] = {};
    for (uint32_t b = 0; b < 7; ++b) {
        w[b].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
        w[b].dstSet = m_gbuffer_set;
        w[b].dstBinding = b;
        w[b].descriptorCount = static_cast<uint32_t>(images[b].size());
        w[b].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w[b].pImageInfo = images[b].data();
    }
    vkUpdateDescriptorSets(m_device.handle(), 7, w, 0, nullptr);
}

void Renderer::recordView(VkCommandBuffer cmd, FrameSlot& slot, uint32_t v, const ViewRequest& r) {
    const ViewTargets& target = m_targets[v];
    mark(cmd, slot, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, viewQuery(v, kViewBegin));
    // Last frame: tonemap read hdr, the lighting pass read the G-buffer and depth.
    vk::ImageTransition depth;
    depth.image = target.depth.handle();
    depth.range = target.depth.range();
    depth.src_stage = kDepthStages | m_gbuffer_readers;
    depth.dst_stage = kDepthStages;
    depth.dst_access = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT |
                       VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    depth.new_layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    const VkPipelineStageFlags2 fs = m_gbuffer_readers;
    // Last frame's motion target was read by later passes or copied out (tests).
    const VkImageMemoryBarrier2 before[6] = {
        vk::toBarrier(
            toAttachment(target.hdr, fs | VK_PIPELINE_STAGE_2_COPY_BIT)),  // + hdr readback
        vk::toBarrier(toAttachment(target.albedo, fs)),
        vk::toBarrier(toAttachment(target.normals, fs)),
        vk::toBarrier(toAttachment(target.material, fs)),
        vk::toBarrier(depth),
        vk::toBarrier(toAttachment(target.motion, fs | VK_PIPELINE_STAGE_2_COPY_BIT))};
    const uint32_t targets = slot.motion ? 5 : 4;  // colour targets of the G-buffer pass
    vk::imageBarriers(cmd, before, targets + 1);
    // By RT pipeline the camera rays are traced before the pass (RtGbufferPass::trace).
    if (slot.rt_primary)
        m_rt_gbuffer->trace(cmd, uint32_t(slot.frame % m_frames_in_flight), slot.set, v, r.width,
                            r.height);

    const std::vector<DrawItem>* lists[] = {&m_scene.draws(), &m_frame_draws};
    buildViewDraws(lists, v, m_view_proj[v], r.camera.eye,
                   m_toggles.coarse_lods ? m_view_pixels_per_unit[v] : 0.0f, m_view_draws);
    countViewDraws(m_view_draws, slot.view_draws[v]);
    VkClearValue zero{};
    VkClearValue far_depth{};
    far_depth.depthStencil = {1.0f, 0};
    const VkImageLayout color = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    const VkRenderingAttachmentInfo gbuffer[5] = {attachment(target.hdr.view(), color, zero),
                                                  attachment(target.albedo.view(), color, zero),
                                                  attachment(target.normals.view(), color, zero),
                                                  attachment(target.material.view(), color, zero),
                                                  attachment(target.motion.view(), color, zero)};
    const VkRenderingAttachmentInfo depth_write =
        attachment(target.depth.view(), VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, far_depth);
    beginPass(cmd, r.width, r.height, gbuffer, targets, &depth_write);
    m_cull = VK_CULL_MODE_NONE;
    if (slot.rt_primary)  // camera rays instead of the draws (RtGbufferPass)
        m_rt_gbuffer->record(cmd, uint32_t(slot.frame % m_frames_in_flight), slot.set, v);
    else
        drawGbuffer(cmd, v, m_view_draws, slot.motion);
    vkCmdEndRendering(cmd);

    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_GRAPHICS_BIT, viewQuery(v, kViewGbufferDone));
    recordGbufferBarriers(cmd, target);
    if (slot.motion) recordMotionDone(cmd, slot, v, r);
    if (rtOn() && !referenceOn()) recordRtShadows(cmd, slot, v, r);
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, viewQuery(v, kViewRtDone));
    if (slot.restir)
        recordRestir(cmd, slot, v, r);  // marks kViewRestirInitialDone between its passes
    else
        mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, viewQuery(v, kViewRestirInitialDone));
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, viewQuery(v, kViewRestirDone));
    if (slot.restir_gi) recordRestirGi(cmd, slot, v, r);
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, viewQuery(v, kViewRestirGiDone));
    if (referenceOn())
        recordReference(cmd, slot, v, r);
    else
        recordLighting(cmd, slot, target, v, r);
    // A fisheye's image has no raster projection: its blended surfaces are not drawn.
    static const ViewDrawLists kNoDraws;
    const bool fisheye = slot.rt_primary && r.camera.lens.kind == LensKind::Fisheye;
    drawBlended(cmd, target, v, r, fisheye ? kNoDraws : m_view_draws);
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, viewQuery(v, kViewEnd));
}

// Between the passes: the G-buffer becomes textures, depth becomes read-only (sampled by
// the lighting pass, tested by blended draws), hdr a storage image the lighting adds to.
void Renderer::recordGbufferBarriers(VkCommandBuffer cmd, const ViewTargets& target) {
    vk::ImageTransition hdr;
    hdr.image = target.hdr.handle();
    hdr.range = target.hdr.range();
    hdr.src_stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
    hdr.src_access = VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT;
    hdr.old_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    if (m_compute_passes) {
        hdr.dst_stage = hdrStorageStages();
        hdr.dst_access = VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
        hdr.new_layout = VK_IMAGE_LAYOUT_GENERAL;
    } else {  // an attachment the lighting blends onto
        hdr.dst_stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        hdr.dst_access =
            VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT;
        hdr.new_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    }
    vk::ImageTransition depth;
    depth.image = target.depth.handle();
    depth.range = target.depth.range();
    depth.src_stage = VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    depth.src_access = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    depth.old_layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    depth.dst_stage = kDepthStages | m_gbuffer_readers;
    depth.dst_access =
        VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    depth.new_layout = VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL;
    const VkImageMemoryBarrier2 barriers[5] = {
        vk::toBarrier(hdr), vk::toBarrier(depth),
        vk::toBarrier(toSampled(target.albedo, m_gbuffer_readers)),
        vk::toBarrier(toSampled(target.normals, m_gbuffer_readers)),
        vk::toBarrier(toSampled(target.material, m_gbuffer_readers))};
    vk::imageBarriers(cmd, barriers, 5);
}

// The view's shadow rays: last frame's lighting pass is done reading the mask before the
// rays write it, and the rays are done before this frame's lighting pass reads it.
void Renderer::recordRtShadows(VkCommandBuffer cmd, FrameSlot& slot, uint32_t v,
                               const ViewRequest& r) {
    const vk::Image& mask = m_targets[v].shadow_mask;
    const VkPipelineStageFlags2 rays = m_rt_pass->stage();
    maskBarrier(cmd, mask, passStage(), VK_ACCESS_2_NONE, rays,
                VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    m_rt_pass->record(cmd, slot.frame % m_frames_in_flight, slot.set, m_gbuffer_set, v, r.width,
                      r.height, slot.restir);
    maskBarrier(cmd, mask, rays, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, passStage(),
                VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
}

void Renderer::drawGbuffer(VkCommandBuffer cmd, uint32_t view, const ViewDrawLists& lists,
                           bool motion) {
    const VkPipeline opaque = motion ? m_gbuffer_motion_pipeline.get() : m_gbuffer_pipeline.get();
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, opaque);
    for (const DrawItem& d : lists.opaque) issue(cmd, d, view, true);
    if (lists.masked.empty()) return;
    const VkPipeline masked =
        motion ? m_gbuffer_masked_motion_pipeline.get() : m_gbuffer_masked_pipeline.get();
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, masked);
    for (const DrawItem& d : lists.masked) issue(cmd, d, view, true);
}

// The view's light added onto the emissive in hdr: a compute dispatch, or a full-screen
// triangle whose pass the blended draws go on in (PassKind).
void Renderer::recordLighting(VkCommandBuffer cmd, const FrameSlot& slot, const ViewTargets& target,
                              uint32_t view, const ViewRequest& r) {
    const VkPipelineBindPoint point = passBindPoint();
    const VkDescriptorSet sets[3] = {slot.set, m_gbuffer_set, target.hdr_storage};
    if (!m_compute_passes) {
        beginHdrPass(cmd, target.hdr, target.depth, r.width, r.height);
        m_cull = VK_CULL_MODE_NONE;
    }
    vkCmdBindPipeline(cmd, point, m_lighting_pipeline.get());
    // Graphics: set 0, bound with the scene layout, stays (the layouts agree up to set 0,
    // push ranges included) for the blended draws that follow in this pass.
    const uint32_t first = m_compute_passes ? 0 : 1;
    vkCmdBindDescriptorSets(cmd, point, m_lighting_pipeline_layout.get(), first,
                            m_compute_passes ? 3 : 1, &sets[first], 0, nullptr);
    const uint32_t flags = (slot.rt_shadows ? LANTERN_LIGHTING_RT_SHADOWS : 0u) |
                           (slot.restir ? LANTERN_LIGHTING_RESTIR : 0u) |
                           (slot.restir_gi ? LANTERN_LIGHTING_RESTIR_GI : 0u);
    const gpu::DrawPush push{0, 0, view, flags};
    vkCmdPushConstants(cmd, m_lighting_pipeline_layout.get(), lightingPushStages(), 0, sizeof(push),
                       &push);
    if (m_compute_passes) {
        const uint32_t g = LANTERN_PASS_GROUP;
        vkCmdDispatch(cmd, (r.width + g - 1) / g, (r.height + g - 1) / g, 1);
    } else {
        vkCmdDraw(cmd, 3, 1, 0, 0);
    }
}

// Water and glass over the lit image, then hdr becomes a texture for tonemap. Compute
// passes: a raster pass of its own, only when the view has any.
void Renderer::drawBlended(VkCommandBuffer cmd, const ViewTargets& target, uint32_t view,
                           const ViewRequest& r, const ViewDrawLists& lists) {
    if (!m_compute_passes) {
        if (!lists.blended.empty()) {
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_blend_pipeline.get());
            for (const DrawItem& d : lists.blended) issue(cmd, d, view, true);
        }
        vkCmdEndRendering(cmd);
        vk::transition(cmd, toSampled(target.hdr, passStage()));
        return;
    }
    vk::ImageTransition hdr;
    hdr.image = target.hdr.handle();
    hdr.range = target.hdr.range();
    hdr.src_stage = hdrStorageStages();
    hdr.src_access = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    hdr.old_layout = VK_IMAGE_LAYOUT_GENERAL;
    if (!lists.blended.empty()) {
        hdr.dst_stage = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
        hdr.dst_access =
            VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT;
        hdr.new_layout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        vk::transition(cmd, hdr);
        beginHdrPass(cmd, target.hdr, target.depth, r.width, r.height);
        m_cull = VK_CULL_MODE_NONE;
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, m_blend_pipeline.get());
        for (const DrawItem& d : lists.blended) issue(cmd, d, view, true);
        vkCmdEndRendering(cmd);
        hdr = toSampled(target.hdr, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT);
    } else {
        hdr.dst_stage = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
        hdr.dst_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
        hdr.new_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    }
    vk::transition(cmd, hdr);
}

}  // namespace lantern::render
