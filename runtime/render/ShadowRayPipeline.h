// ShadowRayPipeline: the RT-pipeline path of a pass whose only rays are shadow rays
// (shaders/RtVisibility.glsl): one ray tracing pipeline of one or more ray generation
// shaders (the pass's variants, e.g. restir-di's initial, spatial and brute-force passes),
// the shadow miss shader (RtShadow.rmiss) and one triangle hit group whose any-hit shader
// alpha-tests masked geometry (RtShadow.rahit), with its shader binding table: one record
// per group, so `trace(raygen)` picks a variant by where the raygen region starts. Used by
// rt-shadows, restir-di and the reference on devices with RT pipelines but no ray query.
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

class ShadowRayPipeline {
public:
    ShadowRayPipeline(const vk::Device& device, VkPipelineLayout layout, VkPipelineCache cache,
                      std::span<const ShaderCode> raygens);
    ShadowRayPipeline(const ShadowRayPipeline&) = delete;
    ShadowRayPipeline& operator=(const ShadowRayPipeline&) = delete;

    VkPipeline handle() const { return m_pipeline.get(); }
    // Binds the pipeline and launches ray generation shader `raygen` (its index in the
    // constructor's list) over width x height invocations.
    void trace(VkCommandBuffer cmd, uint32_t raygen, uint32_t width, uint32_t height) const;

private:
    vk::Owned<VkPipeline> m_pipeline;
    vk::Buffer m_sbt;  // raygen records (one region each), then miss, then hit group
    std::vector<VkStridedDeviceAddressRegionKHR> m_raygen;
    VkStridedDeviceAddressRegionKHR m_miss{}, m_hit{}, m_callable{};
};

}  // namespace lantern::render
