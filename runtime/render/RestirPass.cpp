#include "render/RestirPass.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "render/AliasTable.h"
#include "render/PassHelpers.h"
#include "render/Pipelines.h"
#include "render/RtShadowPass.h"
#include "spv/RestirBruteForce.comp.h"
#include "spv/RestirBruteForce.rgen.h"
#include "spv/RestirInitial.comp.h"
#include "spv/RestirInitial.rgen.h"
#include "spv/RestirSpatial.comp.h"
#include "spv/RestirSpatial.rgen.h"
#include "vk/Barriers.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

constexpr VkDeviceSize kImageTexelBytes = 8;  // RGBA16F
constexpr uint32_t kNoId = 0xffffffffu;
constexpr VkAccessFlags2 kStorageRw =
    VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;

}  // namespace

// The unbiased mode's spatial confidence in a neighbour (RestirSettings::neighbour_m_ref): on
// the arena its per-frame relMSE 0.00129 -> 0.00088 (docs/bench/lavapipe-2026-12-24-restir10);
// the biased one-ray tier's rose 0.00140 -> 0.00147, so it keeps plain M.
const float kNeighbourMRefUnbiased = 128.0f;

void RestirHistorySlots::beginFrame(uint64_t frame, uint64_t keep_frames) {
    m_frame = frame;
    for (Entry& e : m_entries)
        if (e.id != kNoId && frame - e.frame > keep_frames) e = Entry{};
}

RestirHistorySlots::Use RestirHistorySlots::acquire(uint32_t id, uint32_t width, uint32_t height) {
    Use use;
    if (id == kNoId) return use;
    int32_t pick = -1;
    for (size_t i = 0; i < m_entries.size(); ++i) {
        if (m_entries[i].id != id) continue;
        if (m_entries[i].frame == m_frame) return use;  // twice in one frame: none
        pick = int32_t(i);
        use.history = true;
        use.width = m_entries[i].width;
        use.height = m_entries[i].height;
    }
    // A free slot, else the one drawn longest ago but not this frame.
    for (size_t i = 0; pick < 0 && i < m_entries.size(); ++i)
        if (m_entries[i].id == kNoId) pick = int32_t(i);
    for (size_t i = 0; pick < 0 && i < m_entries.size(); ++i) {
        const Entry& e = m_entries[i];
        if (e.frame == m_frame) continue;
        if (pick < 0 || e.frame < m_entries[size_t(pick)].frame) pick = int32_t(i);
    }
    if (pick < 0) return use;
    m_entries[size_t(pick)] = Entry{id, m_frame, width, height};
    use.slot = pick;
    return use;
}

void RestirHistorySlots::reset() {
    for (Entry& e : m_entries) e = Entry{};
}

uint32_t RestirHistorySlots::used() const {
    return uint32_t(std::count_if(m_entries.begin(), m_entries.end(),
                                  [](const Entry& e) { return e.id != kNoId; }));
}

RestirPass::RestirPass(const vk::Device& device, const RestirPassDesc& desc)
    : m_device(device),
      m_desc(desc),
      m_path(device.rayPath()),
      m_stage(m_path == vk::RayPath::Query ? VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT
                                           : VK_PIPELINE_STAGE_2_RAY_TRACING_SHADER_BIT_KHR),
      m_shader_stages(RtShadowPass::shaderStages(m_path)),
      m_bind(m_path == vk::RayPath::Query ? VK_PIPELINE_BIND_POINT_COMPUTE
                                          : VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR),
      m_slots(uint32_t(desc.images.size())) {
    assert(m_path != vk::RayPath::None);
    m_region = desc.max_width * desc.max_height;
    m_history_regions = uint32_t(desc.images.size());
    assert(m_history_regions + 2 <= LANTERN_RESTIR_REGIONS);
    // A history slot's region: the history, then each pixel's fallback (RestirInitial.comp).
    for (uint32_t i = 0; i < m_history_regions + 2; ++i) {  // + two scratch
        const VkDeviceSize reservoirs = VkDeviceSize(m_region) * (i < m_history_regions ? 2 : 1);
        m_regions.emplace_back(m_device, vk::BufferDesc{reservoirs * sizeof(gpu::ReservoirGpu),
                                                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT |
                                                            VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                                                            VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                                        vk::MemoryUse::DeviceLocal});
    }
    for (size_t s = 0; s < desc.tlas.size(); ++s) {
        m_alias.emplace_back(
            m_device,
            vk::BufferDesc{std::max<VkDeviceSize>(aliasCapacity(), 1) * sizeof(gpu::AliasEntryGpu),
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
        if (desc.debug_readback) {
            m_readback.emplace_back(
                m_device,
                vk::BufferDesc{kImageTexelBytes * m_region * desc.images.size(),
                               VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryUse::Readback});
        }
    }
    m_ray_count = vk::Buffer(
        m_device, vk::BufferDesc{16, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
    resetRays();
    createLayouts(desc);
    writeSets(desc);
    createPipelines(desc.cache);
}

void RestirPass::createLayouts(const RestirPassDesc& desc) {
    const VkDevice dev = m_device.handle();
    const VkShaderStageFlags cs = m_shader_stages;  // the any-hit shader reads 0, 2-4 too
    const uint32_t views = LANTERN_MAX_VIEWS;
    const VkDescriptorSetLayoutBinding bindings[10] = {
        {0, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, cs, nullptr},
        {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, views, cs, nullptr},
        {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, LANTERN_RESTIR_REGIONS, cs, nullptr},
        {6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {7, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, views, cs, nullptr},
        {8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {10, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr}};  // 9 is restir-gi's
    const VkDescriptorBindingFlags partial = VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT;
    const VkDescriptorBindingFlags flags[10] = {0, partial, 0, 0, 0, partial, 0, partial, 0, 0};
    m_layout = {dev, createSetLayout(dev, bindings, flags)};
    const VkDescriptorSetLayout sets[3] = {desc.scene_layout, desc.gbuffer_layout, m_layout.get()};
    const VkPushConstantRange push{cs, 0, sizeof(gpu::RestirPush)};
    const VkPipelineLayout layout = createPipelineLayout(dev, sets, push);
    m_pipeline_layout = {dev, layout};
}

void RestirPass::writeSets(const RestirPassDesc& desc) {
    const VkDevice dev = m_device.handle();
    const uint32_t slots = uint32_t(desc.tlas.size());
    const VkDescriptorPoolSize sizes[4] = {
        {VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, slots},
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, LANTERN_MAX_VIEWS * slots},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, (6 + LANTERN_RESTIR_REGIONS) * slots},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, LANTERN_MAX_VIEWS * slots}};
    const VkDescriptorPool pool_handle = createPool(dev, slots, sizes);
    m_pool = {dev, pool_handle};
    std::vector<VkDescriptorImageInfo> images, motion;
    for (VkImageView v : desc.images)
        images.push_back({VK_NULL_HANDLE, v, VK_IMAGE_LAYOUT_GENERAL});
    for (VkImageView v : desc.motion)
        motion.push_back({desc.sampler, v, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
    for (uint32_t s = 0; s < slots; ++s) {
        const VkDescriptorSet set = allocateSet(dev, pool_handle, m_layout.get());
        m_sets.push_back(set);
        const VkWriteDescriptorSetAccelerationStructureKHR as = tlasWrite(desc.tlas[s]);
        const VkDescriptorBufferInfo buffers[5] = {{desc.geometries, 0, VK_WHOLE_SIZE},
                                                   {desc.indices, 0, VK_WHOLE_SIZE},
                                                   {desc.vertices, 0, VK_WHOLE_SIZE},
                                                   {},
                                                   {m_alias[s].handle(), 0, VK_WHOLE_SIZE}};
        std::vector<VkDescriptorBufferInfo> regions;
        for (const vk::Buffer& b : m_regions) regions.push_back({b.handle(), 0, VK_WHOLE_SIZE});
        const VkDescriptorBufferInfo triangles{desc.triangles, 0, VK_WHOLE_SIZE};
        const VkDescriptorBufferInfo rays{m_ray_count.handle(), 0, VK_WHOLE_SIZE};
        VkWriteDescriptorSet w[10];
        for (uint32_t b = 0; b < 10; ++b) {
            w[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            w[b].dstSet = set;
            w[b].dstBinding = b;
            w[b].descriptorCount = 1;
            w[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            if (b >= 2 && b <= 6) w[b].pBufferInfo = &buffers[b - 2];
        }
        w[0].pNext = &as;
        w[0].descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
        w[1].descriptorCount = uint32_t(images.size());
        w[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
        w[1].pImageInfo = images.data();
        w[5].descriptorCount = uint32_t(regions.size());
        w[5].pBufferInfo = regions.data();
        w[7].descriptorCount = uint32_t(motion.size());
        w[7].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w[7].pImageInfo = motion.data();
        w[8].pBufferInfo = &triangles;
        w[9].dstBinding = 10;
        w[9].pBufferInfo = &rays;
        vkUpdateDescriptorSets(dev, 10, w, 0, nullptr);
    }
}

void RestirPass::createPipelines(VkPipelineCache cache) {
    const VkDevice dev = m_device.handle();
    const VkPipelineLayout layout = m_pipeline_layout.get();
    if (m_path == vk::RayPath::Pipeline) {
        const ShaderCode raygens[kPassCount] = {LANTERN_SHADER(kSpv_RestirInitial_rgen),
                                                LANTERN_SHADER(kSpv_RestirSpatial_rgen),
                                                LANTERN_SHADER(kSpv_RestirBruteForce_rgen)};
        m_rt = std::make_unique<ShadowRayPipeline>(m_device, layout, cache, raygens);
        return;
    }
    const ShaderCode shaders[kPassCount] = {LANTERN_SHADER(kSpv_RestirInitial_comp),
                                            LANTERN_SHADER(kSpv_RestirSpatial_comp),
                                            LANTERN_SHADER(kSpv_RestirBruteForce_comp)};
    for (uint32_t p = 0; p < kPassCount; ++p)
        m_compute[p] = createComputePipeline(dev, layout, cache, shaders[p]);
}

bool lightsContinue(std::span<const gpu::LightGpu> prev, std::span<const gpu::LightGpu> cur) {
    if (prev.size() != cur.size()) return false;
    for (size_t i = 0; i < cur.size(); ++i) {
        const glm::vec4 a = prev[i].position_range, b = cur[i].position_range;
        const float range = std::max(a.w, b.w);
        if (glm::length(glm::vec3(b) - glm::vec3(a)) > kLightJumpRanges * range) return false;
        const float pa = lightPower(prev[i]), pb = lightPower(cur[i]);
        if (std::max(pa, pb) > kLightPowerJump * std::min(pa, pb)) return false;
    }
    return true;
}

void RestirPass::beginFrame(uint64_t frame, uint32_t slot, std::span<const gpu::LightGpu> lights) {
    m_frame = frame;
    if (m_slots.used() > 0 && !lightsContinue(m_prev_lights, lights)) {
        m_slots.reset();
        ++m_light_jumps;
    }
    m_prev_lights.assign(lights.begin(), lights.end());
    m_slots.beginFrame(frame, 60);
    // Point lights first (index = light id), then the triangles (index - point lights =
    // triangle index): one table, so candidates go where the power is, whatever its kind.
    m_weights.clear();
    const size_t points = std::min<size_t>(lights.size(), m_desc.light_capacity);
    for (size_t i = 0; i < points; ++i) m_weights.push_back(lightPower(lights[i]));
    m_weights.insert(m_weights.end(), m_desc.triangle_weights.begin(),
                     m_desc.triangle_weights.end());
    buildAliasTable(m_weights, m_table);
    if (!m_table.empty())
        std::memcpy(m_alias[slot].mapped(), m_table.data(),
                    m_table.size() * sizeof(gpu::AliasEntryGpu));
}

uint64_t RestirPass::raysTraced() const {
    uint32_t n = 0;
    std::memcpy(&n, m_ray_count.mapped(), sizeof(n));  // coherent memory
    return n;
}

void RestirPass::resetRays() {
    std::memset(m_ray_count.mapped(), 0, 16);
}

void RestirPass::dispatch(VkCommandBuffer cmd, Pass pass, const gpu::RestirPush& push,
                          uint32_t width, uint32_t height) {
    vkCmdPushConstants(cmd, m_pipeline_layout.get(), m_shader_stages, 0, sizeof(push), &push);
    if (m_rt) {
        m_rt->trace(cmd, pass, width, height);
        return;
    }
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, m_compute[pass].get());
    const uint32_t g = LANTERN_PASS_GROUP;
    vkCmdDispatch(cmd, (width + g - 1) / g, (height + g - 1) / g, 1);
}

// Reservoir regions: history slot s is region s, scratch A and B after them. The initial
// pass (RIS + temporal) reads the slot's previous reservoirs and writes A; the spatial passes
// ping-pong A/B, the first also copying its input (the temporal result) into the slot, which
// the next frame reads as "previous". The history holds temporal reservoirs only: spatial
// output fed back made the biased merge compound frame after frame (per-frame error rose
// from frame 4 to 16). A lone initial pass writes A, copied to the slot.
void RestirPass::record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                        VkDescriptorSet gbuffer_set, uint32_t view, uint32_t view_id,
                        uint32_t width, uint32_t height, const RestirSettings& settings,
                        bool read_back, const std::function<void()>& after_initial) {
    // Earlier passes (this frame's other views, the last frame) are done with the reservoirs
    // and the image (the lighting pass read it).
    vk::memoryBarrier(cmd, m_stage | VK_PIPELINE_STAGE_2_COPY_BIT | m_desc.image_readers,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      m_stage, kStorageRw);
    const VkDescriptorSet sets[3] = {scene_set, gbuffer_set, m_sets[slot]};
    vkCmdBindDescriptorSets(cmd, m_bind, m_pipeline_layout.get(), 0, 3, sets, 0, nullptr);
    const auto mark = [&] {
        if (!after_initial) return;
        after_initial();
        vkCmdBindDescriptorSets(cmd, m_bind, m_pipeline_layout.get(), 0, 3, sets, 0, nullptr);
    };
    gpu::RestirPush push{};
    push.view = view;
    push.frame = uint32_t(m_frame);
    push.triangles = uint32_t(m_desc.triangle_weights.size());
    const uint32_t count = settings.count_rays ? LANTERN_RESTIR_COUNT_RAYS : 0u;
    if (settings.brute_force) {
        push.flags = settings.brute_flags | count;
        dispatch(cmd, kBruteForce, push, width, height);
        mark();
    } else {
        const RestirHistorySlots::Use use = m_slots.acquire(view_id, width, height);
        const uint32_t scratch[2] = {m_history_regions, m_history_regions + 1};
        const uint32_t history = use.slot >= 0 ? uint32_t(use.slot) : 0;
        const uint32_t passes = 1 + settings.spatial_passes;
        // Scale the 1080p radius to this view's height, at least 1.5 pixels.
        push.radius = std::max(1.5f, float(LANTERN_RESTIR_RADIUS_1080P) * float(height) / 1080.0f);
        push.history_region = history;
        push.neighbour_m_ref = settings.neighbour_m_ref >= 0.0f ? settings.neighbour_m_ref
                               : settings.unbiased              ? kNeighbourMRefUnbiased
                                                                : 0.0f;
        const bool one_ray = settings.final_visibility && !settings.unbiased;
        for (uint32_t k = 0; k < passes; ++k) {
            const bool last = k + 1 == passes;
            push.pass = k;
            push.flags = (last ? LANTERN_RESTIR_SHADE : 0u) | count;
            push.out_region = scratch[k % 2];
            if (one_ray && use.slot >= 0 && (k == 0 || last))
                push.flags |= LANTERN_RESTIR_WRITE_BACK;
            if (k == 0) {
                // A frame with no history (a disocclusion of the whole view, a light jump) traces
                // its candidates too: nothing reused can stand for them yet.
                if (!one_ray || !use.history) push.flags |= LANTERN_RESTIR_VISIBILITY;
                if (settings.temporal && use.history) push.flags |= LANTERN_RESTIR_TEMPORAL;
                push.in_region = history;
                push.prev_width = use.width;
                push.prev_height = use.height;
            } else {
                push.in_region = scratch[(k - 1) % 2];
                if (k == 1 && use.slot >= 0) push.flags |= LANTERN_RESTIR_STORE_HISTORY;
                if (settings.unbiased) push.flags |= LANTERN_RESTIR_UNBIASED;
            }
            dispatch(cmd, k == 0 ? kInitial : kSpatial, push, width, height);
            if (k == 0) mark();
            if (!last)
                vk::memoryBarrier(cmd, m_stage, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, m_stage,
                                  kStorageRw);
        }
        if (passes == 1 && use.slot >= 0) {
            vk::memoryBarrier(cmd, m_stage, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                              VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
            const VkBufferCopy copy{0, 0, VkDeviceSize(width) * height * sizeof(gpu::ReservoirGpu)};
            vkCmdCopyBuffer(cmd, m_regions[scratch[0]].handle(), m_regions[history].handle(), 1,
                            &copy);
        }
    }
    vk::memoryBarrier(cmd, m_stage, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, m_desc.image_readers,
                      VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    if (read_back && !m_readback.empty()) copyOut(cmd, slot, view, width, height);
}

void RestirPass::copyOut(VkCommandBuffer cmd, uint32_t slot, uint32_t view, uint32_t width,
                         uint32_t height) {
    // GENERAL → TRANSFER_SRC for the copy and back (validation warns about copies from
    // GENERAL); the lighting pass reads it after (image_readers).
    vk::ImageTransition t;
    t.image = m_desc.image_handles[view];
    t.range = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    t.src_stage = m_stage | m_desc.image_readers;
    t.src_access = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    t.old_layout = VK_IMAGE_LAYOUT_GENERAL;
    t.dst_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
    t.dst_access = VK_ACCESS_2_TRANSFER_READ_BIT;
    t.new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    vk::transition(cmd, t);
    VkBufferImageCopy region{};
    region.bufferOffset = VkDeviceSize(view) * m_region * kImageTexelBytes;
    region.bufferRowLength = width;
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width, height, 1};
    vkCmdCopyImageToBuffer(cmd, m_desc.image_handles[view], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                           m_readback[slot].handle(), 1, &region);
    t.src_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
    t.src_access = VK_ACCESS_2_NONE;
    t.old_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    t.dst_stage = m_desc.image_readers | m_stage;
    t.dst_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    t.new_layout = VK_IMAGE_LAYOUT_GENERAL;
    vk::transition(cmd, t);
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
}

std::vector<glm::vec4> RestirPass::readback(uint32_t slot, uint32_t view, uint32_t width,
                                            uint32_t height) const {
    std::vector<glm::vec4> out;
    if (m_readback.empty()) return out;
    const vk::Buffer& buffer = m_readback[slot];
    buffer.invalidate();
    const auto* base = static_cast<const uint8_t*>(buffer.mapped()) +
                       VkDeviceSize(view) * m_region * kImageTexelBytes;
    out.resize(size_t(width) * height);
    for (size_t i = 0; i < out.size(); ++i) {
        uint64_t packed = 0;
        std::memcpy(&packed, base + i * kImageTexelBytes, sizeof(packed));
        out[i] = glm::unpackHalf4x16(packed);
    }
    return out;
}

}  // namespace lantern::render
