// ShadowRayPipeline: the RT-pipeline path of a ray-traced pass (the raygen variants of
// shaders/RtPath.glsl): one ray tracing pipeline of one or more ray generation shaders (the
// pass's variants, e.g. restir-di's initial, spatial and brute-force passes) with its shader
// binding table, so `trace(raygen)` picks a variant by where the raygen region starts. Always
// the shadow rays' shaders (shaders/RtVisibility.glsl): miss 0 (RtShadow.rmiss) and hit group
// 0, an any-hit shader alone (RtShadow.rahit: alpha test; shadow rays skip closest hits and
// end at the first hit). With RayHits::Closest also closest-hit rays (shaders/RtClosest.glsl):
// miss 1 (RtClosest.rmiss) and hit groups 1 (LANTERN_RT_HIT_ALPHA: RtClosest.rchit +
// RtShadow.rahit) and 2 (LANTERN_RT_HIT_PRIMARY: RtClosest.rchit + RtPrimary.rahit, the raster's
// face and alpha rules). Every TLAS instance has SBT offset 0 and rays stride 0, so a ray's
// hit group is its sbtRecordOffset. One record per group. Used by rt-shadows, restir-di,
// restir-gi, the RT G-buffer and the reference on devices with RT pipelines but no ray query.
//
// Contract: render thread; made on a Device whose rayPath() is Pipeline with a pipeline
// layout whose stages include RAYGEN and ANY_HIT (RtShadowPass::shaderStages) and whose set 0
// and set 2 bindings 2-4 are RtAlpha.glsl's. Owns the pipeline and the SBT buffer (host-
// visible, written once); borrows the layout. The caller binds the descriptor sets and
// pushes constants with the RAY_TRACING bind point.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "render/Pipelines.h"
#include "vk/Device.h"
#include "vk/Owned.h"
#include "vk/Resources.h"

namespace lantern::render {

// The rays a pipeline's raygen shaders trace besides shadow rays.
enum class RayHits { Shadow, Closest };

class ShadowRayPipeline {
public:
    ShadowRayPipeline(const vk::Device& device, VkPipelineLayout layout, VkPipelineCache cache,
                      std::span<const ShaderCode> raygens, RayHits hits = RayHits::Shadow);
    ShadowRayPipeline(const ShadowRayPipeline&) = delete;
    ShadowRayPipeline& operator=(const ShadowRayPipeline&) = delete;

    VkPipeline handle() const { return m_pipeline.get(); }
    // Binds the pipeline and launches ray generation shader `raygen` (its index in the
    // constructor's list) over width x height invocations.
    void trace(VkCommandBuffer cmd, uint32_t raygen, uint32_t width, uint32_t height) const;

private:
    void writeSbt(const vk::Device& device, uint32_t raygens, uint32_t misses, uint32_t hit_groups);

    vk::Owned<VkPipeline> m_pipeline;
    vk::Buffer m_sbt;  // raygen records (one region each), then the misses, then the hit groups
    std::vector<VkStridedDeviceAddressRegionKHR> m_raygen;
    VkStridedDeviceAddressRegionKHR m_miss{}, m_hit{}, m_callable{};
};

}  // namespace lantern::render
