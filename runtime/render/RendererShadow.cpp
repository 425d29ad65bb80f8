// Renderer, the sun's shadow map. The static casters are drawn once into a cached map;
// every frame the texel rectangles the moving casters touched last frame or touch now
// are restored from it and the moving casters drawn over them (render/ShadowRegions.h),
// so the sampled map equals one drawn from scratch. RenderToggles::static_shadow_cache
// off redraws every caster every frame (the bench's comparison).
#include "render/FrameQueries.h"
#include "render/PassHelpers.h"
#include "render/Renderer.h"
#include "vk/Barriers.h"

namespace lantern::render {

namespace {

constexpr VkPipelineStageFlags2 kDepthStages =
    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
constexpr VkAccessFlags2 kDepthAccess =
    VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;

VkRect2D toRect(const TexelRect& r) {
    return {{r.x0, r.y0}, {uint32_t(r.x1 - r.x0), uint32_t(r.y1 - r.y0)}};
}

}  // namespace

// Casters of `which` kind, opaque ones first through the pipeline without a fragment
// stage. Both faces: thin walls and open meshes must still block the sun.
void Renderer::drawShadowCasters(VkCommandBuffer cmd, ShadowCasters which) {
    const std::vector<DrawItem>* lists[] = {&m_scene.draws(), &m_frame_draws};
    for (int alpha = 0; alpha < 2; ++alpha) {
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS,
                          alpha ? m_shadow_alpha_pipeline.get() : m_shadow_pipeline.get());
        for (int l = 0; l < 2; ++l) {
            if ((l == 0 && which == ShadowCasters::Dynamic) ||
                (l == 1 && which == ShadowCasters::Static))
                continue;
            for (const DrawItem& d : *lists[l]) {
                if (!d.cast_shadow || (d.alpha_mode != AlphaMode::Opaque) != bool(alpha)) continue;
                issue(cmd, d, 0, false);
            }
        }
    }
}

// Draws casters into `image` (cleared, or loaded when `load`) over `area`.
void Renderer::shadowPass(VkCommandBuffer cmd, const vk::Image& image, ShadowCasters which,
                          bool load, VkRect2D area) {
    VkClearValue clear{};
    clear.depthStencil = {1.0f, 0};
    const VkRenderingAttachmentInfo depth =
        attachment(image.view(), VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, clear, true, load);
    beginPass(cmd, m_desc.shadow_size, m_desc.shadow_size, nullptr, 0, &depth, area);
    m_cull = VK_CULL_MODE_NONE;
    vkCmdSetDepthBias(cmd, 1.25f, 0.0f, 1.75f);
    drawShadowCasters(cmd, which);
    vkCmdEndRendering(cmd);
}

void Renderer::recordShadow(VkCommandBuffer cmd, FrameSlot& slot) {
    mark(cmd, slot, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, kShadowBegin);
    const VkRect2D whole{{0, 0}, {m_desc.shadow_size, m_desc.shadow_size}};
    vk::ImageTransition map;
    map.image = m_shadow_map.handle();
    map.range = m_shadow_map.range();
    map.src_stage = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;  // the previous frame's views
    map.old_layout =
        m_shadow_map_ready ? VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL : VK_IMAGE_LAYOUT_UNDEFINED;
    if (!m_toggles.static_shadow_cache) {
        map.old_layout = VK_IMAGE_LAYOUT_UNDEFINED;  // cleared anyway
        m_shadow_map_cached = false;                 // the cache restores it all when back on
        map.dst_stage = kDepthStages;
        map.dst_access = kDepthAccess;
        map.new_layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        vk::transition(cmd, map);
        shadowPass(cmd, m_shadow_map, ShadowCasters::All, false, whole);
    } else if (!updateShadowFromCache(cmd, map)) {
        mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_GRAPHICS_BIT, kShadowEnd);
        return;  // nothing moved: last frame's map is still right
    }
    map.src_stage = VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
    map.src_access = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
    map.old_layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    map.dst_stage = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    map.dst_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    map.new_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    vk::transition(cmd, map);
    m_shadow_map_ready = true;
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_GRAPHICS_BIT, kShadowEnd);
}

// Leaves the map in DEPTH_ATTACHMENT_OPTIMAL with this frame's casters drawn, or
// returns false (map untouched, still SHADER_READ_ONLY) when no rectangle changed.
bool Renderer::updateShadowFromCache(VkCommandBuffer cmd, vk::ImageTransition& map) {
    const uint32_t size = m_desc.shadow_size;
    if (!m_shadow_static_ready) {
        vk::ImageTransition cache;
        cache.image = m_shadow_static.handle();
        cache.range = m_shadow_static.range();
        cache.dst_stage = kDepthStages;
        cache.dst_access = kDepthAccess;
        cache.new_layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        vk::transition(cmd, cache);
        shadowPass(cmd, m_shadow_static, ShadowCasters::Static, false,
                   VkRect2D{{0, 0}, {size, size}});
        cache.src_stage = VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
        cache.src_access = VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
        cache.old_layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        cache.dst_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
        cache.dst_access = VK_ACCESS_2_TRANSFER_READ_BIT;
        cache.new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        vk::transition(cmd, cache);
        m_shadow_static_ready = true;
    }
    // This frame's moving casters, and what to restore: where they were and where they go.
    std::vector<TexelRect>& now = m_shadow_now;
    now.clear();
    for (const DrawItem& d : m_frame_draws) {
        if (!d.cast_shadow) continue;
        const TexelRect r = projectBox(m_shadow_view_proj, d.bounds_min, d.bounds_max, size, 2);
        if (!r.empty()) now.push_back(r);
    }
    std::vector<TexelRect>& restore = m_shadow_restore;
    restore = now;
    if (m_shadow_map_cached) {
        restore.insert(restore.end(), m_shadow_last.begin(), m_shadow_last.end());
    } else {
        restore.assign(1, TexelRect{0, 0, int32_t(size), int32_t(size)});
    }
    mergeOverlapping(restore);
    if (restore.empty()) return false;
    map.src_access = VK_ACCESS_2_NONE;
    map.dst_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
    map.dst_access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    map.new_layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    vk::transition(cmd, map);
    m_shadow_copies.clear();
    for (const TexelRect& r : restore) {
        VkImageCopy c{};
        c.srcSubresource = {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0, 1};
        c.dstSubresource = c.srcSubresource;
        c.srcOffset = c.dstOffset = {r.x0, r.y0, 0};
        c.extent = {uint32_t(r.x1 - r.x0), uint32_t(r.y1 - r.y0), 1};
        m_shadow_copies.push_back(c);
    }
    vkCmdCopyImage(cmd, m_shadow_static.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                   m_shadow_map.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                   uint32_t(m_shadow_copies.size()), m_shadow_copies.data());
    map.src_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
    map.src_access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    map.old_layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    map.dst_stage = kDepthStages;
    map.dst_access = kDepthAccess;
    map.new_layout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
    vk::transition(cmd, map);
    if (!now.empty()) {
        shadowPass(cmd, m_shadow_map, ShadowCasters::Dynamic, true, toRect(boundingRect(now)));
    }
    m_shadow_last = now;
    m_shadow_map_cached = true;
    return true;
}

}  // namespace lantern::render
