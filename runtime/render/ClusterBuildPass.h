// ClusterBuildPass: the light clusters built on the GPU (compute), for devices whose CPU
// would otherwise bound the frame (on the H200 the CPU build took 1.2 ms a 640x360 view and
// 15.6 ms of host frame for four 1280x720 views, against 4.6 ms of GPU). The same clusters,
// test and order as LightClusters.h's CPU build (the math is shared/ClusterMath.h's):
//   1 ClusterFootprint.comp  per view, one invocation per (light, slice): the slab's tile rect;
//   2 ClusterLights.comp     per view, one invocation per cluster (8x8 tiles of one slice a
//                            workgroup, lights staged through shared memory 64 at a time,
//                            brightest first): counts the lights that reach it;
//   3 ClusterAlloc.comp      per view in view order: each cluster's range of the shared index
//                            buffer (one atomic per workgroup); past the room left every
//                            cluster keeps an equal share of its brightest and the rest are
//                            counted as dropped, the CPU build's rule;
//   4 ClusterLights.comp     again, writing the first `count` lights of each cluster.
// Counting first and writing second costs the loop twice but needs no per-cluster cap and no
// sort: a cluster's list is in light order by construction, whatever order threads run in
// (only where a list starts in the buffer depends on scheduling). Per-light footprints appended
// with atomics would need a sort per cluster to keep brightest first.
// Contract: render thread; created by the renderer on a device it runs the build on. Owns
// its layouts, pipelines, one set per frame slot and per slot the order, footprint, count and
// counter buffers and the counters' readback; reads the renderer's per-slot views and lights
// buffers and writes its cluster buffer (headers first, as the CPU build does). record() is
// called once per frame for the slot's views; stats() after that slot's fence.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "render/LightClusters.h"
#include "vk/Device.h"
#include "vk/Owned.h"
#include "vk/Resources.h"

namespace lantern::render {

struct ClusterBuildDesc {
    VkPipelineCache cache = VK_NULL_HANDLE;
    uint32_t max_views = 1;
    uint32_t max_lights = 1;    // lights a frame may have (the footprints' size)
    uint32_t max_clusters = 1;  // clusters of every view together (the counts' size)
    // Per frame slot: the renderer's ViewGpu and LightGpu buffers, and its cluster buffer.
    std::vector<VkBuffer> views, lights, clusters;
};

struct ClusterBuildFrame {
    uint32_t slot = 0;
    std::span<const uint32_t> order;     // light indices, brightest first (the lists' order)
    std::span<const ClusterGrid> grids;  // per view, in the views buffer's order
    uint32_t list_start = 0;             // first word past every view's headers
    uint32_t capacity = 0;               // the cluster buffer's words
    uint32_t cap_per_cluster = 0;        // tests: at most this many a cluster (0: no cap)
    VkPipelineStageFlags2 readers = 0;   // the stages that read the lists afterwards
};

struct ClusterBuildStats {
    uint64_t entries = 0;  // light-cluster pairs listed, all views
    uint32_t max_per_cluster = 0;
    uint64_t dropped = 0;  // entries that did not fit
};

class ClusterBuildPass {
public:
    ClusterBuildPass(const vk::Device& device, const ClusterBuildDesc& desc);
    ClusterBuildPass(const ClusterBuildPass&) = delete;
    ClusterBuildPass& operator=(const ClusterBuildPass&) = delete;

    // Records the build of every view's clusters; the frame's views and lights must be in
    // the slot's buffers by submit. Ends with the lists visible to `readers`.
    void record(VkCommandBuffer cmd, const ClusterBuildFrame& frame);
    // The counters of the slot's last build; valid once its frame has completed.
    ClusterBuildStats stats(uint32_t slot) const;

private:
    struct Slot {
        vk::Buffer order;  // Upload: the frame's importance order
        vk::Buffer footprints;
        vk::Buffer counts;
        vk::Buffer counters;  // LANTERN_CLUSTER_* words
        vk::Buffer counters_readback;
        VkDescriptorSet set = VK_NULL_HANDLE;
        uint32_t views = 0;  // built last time
    };
    void createLayouts();
    void createSlots(const ClusterBuildDesc& desc);
    void dispatch(VkCommandBuffer cmd, VkPipeline pipeline, const Slot& slot,
                  const gpu::ClusterPush& push, uint32_t x, uint32_t y, uint32_t z);

    const vk::Device& m_device;
    uint32_t m_max_lights = 0;
    vk::Owned<VkDescriptorSetLayout> m_layout;
    vk::Owned<VkPipelineLayout> m_pipeline_layout;
    vk::Owned<VkDescriptorPool> m_pool;
    vk::Owned<VkPipeline> m_footprint, m_lights, m_alloc;
    vk::Buffer m_zeros;  // what the counters are reset from
    std::vector<Slot> m_slots;
};

}  // namespace lantern::render
