#include "render/ClusterBuildPass.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "render/PassHelpers.h"
#include "render/Pipelines.h"
#include "shared/ClusterMath.h"
#include "spv/ClusterAlloc.comp.h"
#include "spv/ClusterFootprint.comp.h"
#include "spv/ClusterLights.comp.h"
#include "vk/Barriers.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

constexpr uint32_t kBindings = 7;

// Every pass reads what the one before it wrote (footprints, counts, counters, headers).
void computeToCompute(VkCommandBuffer cmd) {
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
}

}  // namespace

ClusterBuildPass::ClusterBuildPass(const vk::Device& device, const ClusterBuildDesc& desc)
    : m_device(device), m_max_lights(std::max(desc.max_lights, 1u)) {
    assert(desc.views.size() == desc.lights.size() && desc.views.size() == desc.clusters.size());
    createLayouts();
    const VkDevice dev = m_device.handle();
    const VkPipelineLayout layout = m_pipeline_layout.get();
    m_footprint =
        createComputePipeline(dev, layout, desc.cache, LANTERN_SHADER(kSpv_ClusterFootprint_comp));
    m_lights =
        createComputePipeline(dev, layout, desc.cache, LANTERN_SHADER(kSpv_ClusterLights_comp));
    m_alloc =
        createComputePipeline(dev, layout, desc.cache, LANTERN_SHADER(kSpv_ClusterAlloc_comp));
    createSlots(desc);
}

void ClusterBuildPass::createLayouts() {
    const VkDevice dev = m_device.handle();
    VkDescriptorSetLayoutBinding bindings[kBindings];
    for (uint32_t b = 0; b < kBindings; ++b)
        bindings[b] = {b, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT,
                       nullptr};
    m_layout = {dev, createSetLayout(dev, bindings)};
    const VkDescriptorSetLayout sets[1] = {m_layout.get()};
    const VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::ClusterPush)};
    m_pipeline_layout = {dev, createPipelineLayout(dev, sets, push)};
}

void ClusterBuildPass::createSlots(const ClusterBuildDesc& desc) {
    const VkDevice dev = m_device.handle();
    const uint32_t slots = uint32_t(desc.views.size());
    const VkDescriptorPoolSize sizes[1] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kBindings * slots}};
    m_pool = {dev, createPool(dev, slots, sizes)};
    const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    m_zeros = vk::Buffer(m_device, {sizeof(uint32_t) * LANTERN_CLUSTER_COUNTER_WORDS,
                                    VK_BUFFER_USAGE_TRANSFER_SRC_BIT, vk::MemoryUse::Upload});
    std::memset(m_zeros.mapped(), 0, sizeof(uint32_t) * LANTERN_CLUSTER_COUNTER_WORDS);
    for (uint32_t s = 0; s < slots; ++s) {
        Slot slot;
        slot.order =
            vk::Buffer(m_device, {sizeof(uint32_t) * m_max_lights, storage, vk::MemoryUse::Upload});
        slot.footprints = vk::Buffer(
            m_device, {sizeof(glm::uvec4) * desc.max_views * m_max_lights * LANTERN_CLUSTER_SLICES,
                       storage, vk::MemoryUse::DeviceLocal});
        slot.counts = vk::Buffer(m_device, {sizeof(uint32_t) * std::max(desc.max_clusters, 1u),
                                            storage, vk::MemoryUse::DeviceLocal});
        slot.counters = vk::Buffer(m_device, {sizeof(uint32_t) * LANTERN_CLUSTER_COUNTER_WORDS,
                                              storage | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                              vk::MemoryUse::DeviceLocal});
        slot.counters_readback =
            vk::Buffer(m_device, {sizeof(uint32_t) * LANTERN_CLUSTER_COUNTER_WORDS,
                                  VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryUse::Readback});
        std::memset(slot.counters_readback.mapped(), 0,
                    sizeof(uint32_t) * LANTERN_CLUSTER_COUNTER_WORDS);
        slot.set = allocateSet(dev, m_pool.get(), m_layout.get());
        const VkDescriptorBufferInfo buffers[kBindings] = {
            {desc.views[s], 0, VK_WHOLE_SIZE},
            {desc.lights[s], 0, VK_WHOLE_SIZE},
            {slot.order.handle(), 0, VK_WHOLE_SIZE},
            {desc.clusters[s], 0, VK_WHOLE_SIZE},
            {slot.footprints.handle(), 0, VK_WHOLE_SIZE},
            {slot.counts.handle(), 0, VK_WHOLE_SIZE},
            {slot.counters.handle(), 0, VK_WHOLE_SIZE}};
        VkWriteDescriptorSet w[kBindings];
        for (uint32_t b = 0; b < kBindings; ++b) {
            w[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            w[b].dstSet = slot.set;
            w[b].dstBinding = b;
            w[b].descriptorCount = 1;
            w[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            w[b].pBufferInfo = &buffers[b];
        }
        vkUpdateDescriptorSets(dev, kBindings, w, 0, nullptr);
        m_slots.push_back(std::move(slot));
    }
}

void ClusterBuildPass::dispatch(VkCommandBuffer cmd, VkPipeline pipeline, const Slot& slot,
                                const gpu::ClusterPush& push, uint32_t x, uint32_t y, uint32_t z) {
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, m_pipeline_layout.get(), 0, 1,
                            &slot.set, 0, nullptr);
    vkCmdPushConstants(cmd, m_pipeline_layout.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(push),
                       &push);
    if (x > 0 && y > 0 && z > 0) vkCmdDispatch(cmd, x, y, z);
}

void ClusterBuildPass::record(VkCommandBuffer cmd, const ClusterBuildFrame& frame) {
    Slot& slot = m_slots[frame.slot];
    const uint32_t lights = std::min<uint32_t>(uint32_t(frame.order.size()), m_max_lights);
    if (lights > 0) std::memcpy(slot.order.mapped(), frame.order.data(), sizeof(uint32_t) * lights);
    slot.views = uint32_t(frame.grids.size());
    // The counters start at 0 (copied from zeros: the last frame of this slot has completed,
    // its fence, so nothing reads them any more).
    const VkBufferCopy zero{0, 0, sizeof(uint32_t) * LANTERN_CLUSTER_COUNTER_WORDS};
    vkCmdCopyBuffer(cmd, m_zeros.handle(), slot.counters.handle(), 1, &zero);
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                      VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    gpu::ClusterPush push{};
    push.light_count = lights;
    push.list_start = frame.list_start;
    push.capacity = frame.capacity;
    push.cap_per_cluster = frame.cap_per_cluster;
    const uint32_t g = LANTERN_CLUSTER_GROUP, slices = LANTERN_CLUSTER_SLICES;
    const uint32_t footprint_groups = (lights * slices + 63) / 64;
    for (uint32_t v = 0; v < slot.views; ++v) {
        push.view = v;
        dispatch(cmd, m_footprint.get(), slot, push, footprint_groups, 1, 1);
    }
    computeToCompute(cmd);
    for (uint32_t v = 0; v < slot.views; ++v) {
        const ClusterGrid& grid = frame.grids[v];
        push.view = v;
        dispatch(cmd, m_lights.get(), slot, push, (grid.tiles_x + g - 1) / g,
                 (grid.tiles_y + g - 1) / g, slices);
    }
    for (uint32_t v = 0; v < slot.views; ++v) {
        computeToCompute(cmd);  // counts; then the ranges of the views before this one
        push.view = v;
        dispatch(cmd, m_alloc.get(), slot, push, (frame.grids[v].clusters() + 63) / 64, 1, 1);
    }
    computeToCompute(cmd);
    push.write = 1;
    for (uint32_t v = 0; v < slot.views; ++v) {
        const ClusterGrid& grid = frame.grids[v];
        push.view = v;
        dispatch(cmd, m_lights.get(), slot, push, (grid.tiles_x + g - 1) / g,
                 (grid.tiles_y + g - 1) / g, slices);
    }
    // Headers and lists to the frame's readers; the counters to the host for telemetry.
    VkMemoryBarrier2 after[2] = {{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2},
                                 {VK_STRUCTURE_TYPE_MEMORY_BARRIER_2}};
    after[0].srcStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    after[0].srcAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    after[0].dstStageMask = frame.readers;
    after[0].dstAccessMask = VK_ACCESS_2_SHADER_STORAGE_READ_BIT;
    after[1] = after[0];
    after[1].dstStageMask = VK_PIPELINE_STAGE_2_COPY_BIT;
    after[1].dstAccessMask = VK_ACCESS_2_TRANSFER_READ_BIT;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 2;
    dep.pMemoryBarriers = after;
    vkCmdPipelineBarrier2(cmd, &dep);
    const VkBufferCopy copy{0, 0, sizeof(uint32_t) * LANTERN_CLUSTER_COUNTER_WORDS};
    vkCmdCopyBuffer(cmd, slot.counters.handle(), slot.counters_readback.handle(), 1, &copy);
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

ClusterBuildStats ClusterBuildPass::stats(uint32_t slot_index) const {
    const Slot& slot = m_slots[slot_index];
    slot.counters_readback.invalidate();
    const auto* c = static_cast<const uint32_t*>(slot.counters_readback.mapped());
    ClusterBuildStats s;
    s.dropped = c[LANTERN_CLUSTER_DROPPED];
    s.max_per_cluster = c[LANTERN_CLUSTER_MAX];
    for (uint32_t v = 0; v < slot.views; ++v) s.entries += c[LANTERN_CLUSTER_ALLOCATED + v];
    return s;
}

}  // namespace lantern::render
