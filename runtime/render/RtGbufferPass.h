// RtGbufferPass: ray-traced primary visibility (RenderToggles::rt_primary, `--primary rt`):
// per view, in place of the raster G-buffer's draws, one full-screen triangle whose fragment
// shader (shaders/RtGbuffer.frag) traces each pixel's camera ray through the view's lens
// (shaders/Lens.glsl: pinhole, or the equidistant fisheye of `--lens fisheye:DEG`) by ray
// query on the frame's TLAS and writes the raster G-buffer's five targets and depth with the
// raster's encodings and material evaluation (Material.glsl), motion vectors through the
// previous frame's lens. Recorded inside the renderer's G-buffer rendering pass, so every
// reader, layout and barrier is the raster's.
//
// Contract: render thread; made at renderer start on a Device whose rayPath() is Query (a
// fragment shader with ray queries: no RT-pipeline variant yet). Owns its set 2 layout (the
// TLAS, the geometry table, indices, vertices — RtAlpha.glsl's numbering — and RtScene's
// per-slot TLAS-instance → instance-buffer map), the pipeline layout (sets 0 scene, 1 the
// G-buffer layout, unused, 2 this; DrawPush), the pipeline and one set per frame slot.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "render/Pipelines.h"
#include "vk/Device.h"
#include "vk/Owned.h"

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
};

class RtGbufferPass {
public:
    RtGbufferPass(const vk::Device& device, const RtGbufferPassDesc& desc);
    RtGbufferPass(const RtGbufferPass&) = delete;
    RtGbufferPass& operator=(const RtGbufferPass&) = delete;

    // Inside the view's G-buffer rendering pass (all five targets and depth): every pixel of
    // the view. Leaves set 0 bound and compatible with the scene pipeline layout.
    void record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set, uint32_t view);

private:
    const vk::Device& m_device;
    vk::Owned<VkDescriptorSetLayout> m_layout;
    vk::Owned<VkPipelineLayout> m_pipeline_layout;
    vk::Owned<VkDescriptorPool> m_pool;
    vk::Owned<VkPipeline> m_pipeline;
    std::vector<VkDescriptorSet> m_sets;  // per frame slot
};

}  // namespace lantern::render
