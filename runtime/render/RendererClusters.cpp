// Renderer, light clusters: the CPU build (LightClusters.h, in writeFrameData) or the compute
// build (ClusterBuildPass.h, recorded first in the frame), by RenderToggles::cluster_build.
#include "render/FrameQueries.h"
#include "render/Renderer.h"
#include "vk/Device.h"

namespace lantern::render {

// The brute-force reference lists stay the CPU's (a test image, every light everywhere).
bool Renderer::gpuClustersFor() const {
    if (m_desc.reference_lights) return false;
    switch (m_toggles.cluster_build) {
        case ClusterBuild::Cpu:
            return false;
        case ClusterBuild::Gpu:
            return true;
        case ClusterBuild::Auto:
            break;
    }
    return m_device.info().type != VK_PHYSICAL_DEVICE_TYPE_CPU;
}

void Renderer::recordClusters(VkCommandBuffer cmd, FrameSlot& slot) {
    // Timestamps: written every frame (reading the pool waits for every slot). Fences: a mark
    // is a submit and a wait, so a frame without the pass makes none.
    if (!slot.gpu_clusters) {
        if (!slot.fenced) {
            mark(cmd, slot, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, kClustersBegin);
            mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, kClustersEnd);
        }
        return;
    }
    // Made at its first frame, not at start: a CPU device that never forces it compiles
    // nothing (llvmpipe compiles at pipeline creation).
    if (!m_cluster_build) {
        ClusterBuildDesc desc;
        desc.cache = m_desc.pipeline_cache;
        desc.max_views = m_desc.max_views;
        desc.max_lights = uint32_t(m_lighting.lights.size() + m_desc.max_dynamic_lights);
        desc.max_clusters = m_cluster_headers / 2;
        for (uint32_t s = 0; s < kFramesInFlight; ++s) {
            desc.views.push_back(m_slots[s].views.handle());
            desc.lights.push_back(m_slots[s].lights.handle());
            desc.clusters.push_back(m_slots[s].clusters.handle());
        }
        m_cluster_build = std::make_unique<ClusterBuildPass>(m_device, desc);
    }
    mark(cmd, slot, VK_PIPELINE_STAGE_2_TOP_OF_PIPE_BIT, kClustersBegin);
    ClusterBuildFrame frame;
    frame.slot = uint32_t(slot.frame % m_frames_in_flight);
    frame.order = m_light_order;
    frame.grids = m_cluster_grids;
    frame.list_start = m_cluster_headers;
    frame.capacity = m_cluster_words;
    frame.cap_per_cluster = m_desc.cluster_light_cap;
    // The lighting pass (compute or fragment), the blended draws, the shadow rays.
    frame.readers = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT |
                    VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT |
                    (m_rt_pass ? m_rt_pass->stage() : VK_PIPELINE_STAGE_2_NONE);
    m_cluster_build->record(cmd, frame);
    mark(cmd, slot, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, kClustersEnd);
}

}  // namespace lantern::render
