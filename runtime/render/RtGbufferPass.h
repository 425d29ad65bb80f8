// RtGbufferPass: ray-traced primary visibility (RenderToggles::rt_primary, `--primary rt`):
// per view, in place of the raster G-buffer's draws, each pixel's camera ray traced through
// the view's lens (shaders/Lens.glsl: pinhole, or the equidistant fisheye of `--lens
// fisheye:DEG`) on the frame's TLAS, writing the raster G-buffer's five targets and depth with
// the raster's encodings and material evaluation (Material.glsl), motion vectors through the
// previous frame's lens. One description of that texel (shaders/RtGbuffer.glsl), two paths:
// - ray query (vk::RayPath::Query): inside the renderer's G-buffer rendering pass, one
//   full-screen triangle whose fragment shader traces (RtGbuffer.frag) and writes the
//   attachments itself;
// - RT pipeline (Pipeline, the H100's driver): before the rendering pass, `trace` launches a
//   ray generation shader (RtGbuffer.rgen, one ShadowRayPipeline with closest hits: hit group
//   LANTERN_RT_HIT_PRIMARY) that stores the texels in staging storage images (storable
//   formats: RGBA16F hdr / normals / motion, RGBA32F linear albedo, RGBA8 material, R32F
//   depth); inside the pass, a full-screen triangle (RtGbufferCopy.frag) copies them into the
//   attachments and gl_FragDepth (D32 and the sRGB albedo cannot be storage images).
// Either way every reader, layout and barrier after the rendering pass is the raster's.
//
// Contract: render thread; made at renderer start on a Device with a ray path. Owns its set 2
// layout (the TLAS, the geometry table, indices, vertices — RtAlpha.glsl's numbering —,
// RtScene's per-slot TLAS-instance → instance-buffer map and, by RT pipeline, the staging
// images), the pipeline layouts (sets 0 scene, 1 the G-buffer layout, unused, 2 this;
// DrawPush), the pipelines, one set per frame slot and the staging images (one set at the
// largest view size, shared by the views: `trace` orders itself after the last copy).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "render/Pipelines.h"
#include "render/ShadowRayPipeline.h"
#include "vk/Device.h"
#include "vk/Owned.h"
#include "vk/Resources.h"

namespace lantern::render {

struct RtGbufferPassDesc {
    VkDescriptorSetLayout scene_layout = VK_NULL_HANDLE;
    VkDescriptorSetLayout gbuffer_layout = VK_NULL_HANDLE;
    VkPipelineCache cache = VK_NULL_HANDLE;
    std::vector<VkAccelerationStructureKHR> tlas;  // per frame slot
    std::vector<VkBuffer> scene_instances;         // per frame slot (RtScene::sceneInstances)
    VkBuffer geometries = VK_NULL_HANDLE;
    VkBuffer indices = VK_NULL_HANDLE;
    VkBuffer vertices = VK_NULL_HANDLE;
    // The G-buffer pass's targets with motion (hdr, albedo, normals, material, motion), depth.
    std::array<VkFormat, kMaxColorTargets> color_formats{};
    VkFormat depth_format = VK_FORMAT_UNDEFINED;
    uint32_t max_width = 0;  // the largest view: the RT pipeline's staging images
    uint32_t max_height = 0;
};

class RtGbufferPass {
public:
    RtGbufferPass(const vk::Device& device, const RtGbufferPassDesc& desc);
    RtGbufferPass(const RtGbufferPass&) = delete;
    RtGbufferPass& operator=(const RtGbufferPass&) = delete;

    // Before the view's G-buffer rendering pass, outside it: by RT pipeline, the camera rays
    // of width x height pixels into the staging images. By ray query: nothing.
    void trace(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set, uint32_t view,
               uint32_t width, uint32_t height);
    // Inside the view's G-buffer rendering pass (all five targets and depth): every pixel of
    // the view, traced (ray query) or copied from `trace`'s images (RT pipeline). Leaves set 0
    // bound and compatible with the scene pipeline layout.
    void record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set, uint32_t view);
    vk::RayPath path() const { return m_path; }

private:
    void createStaging(const RtGbufferPassDesc& desc);
    void writeSets(const RtGbufferPassDesc& desc, std::span<const VkDescriptorSetLayoutBinding> b);

    const vk::Device& m_device;
    vk::RayPath m_path;
    vk::Owned<VkDescriptorSetLayout> m_layout;
    vk::Owned<VkPipelineLayout> m_pipeline_layout;  // the fragment shader's (scene push range)
    vk::Owned<VkPipelineLayout> m_rt_layout;        // RT pipeline: the raygen's
    vk::Owned<VkDescriptorPool> m_pool;
    vk::Owned<VkPipeline> m_pipeline;  // RtGbuffer.frag, or RtGbufferCopy.frag
    std::unique_ptr<ShadowRayPipeline> m_rt;
    std::vector<vk::Image> m_staging;  // RT pipeline: hdr, albedo, normals, material, motion, depth
    bool m_staging_ready = false;      // in GENERAL layout
    std::vector<VkDescriptorSet> m_sets;  // per frame slot
};

}  // namespace lantern::render
