#include "render/RestirGiPass.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include <glm/gtc/packing.hpp>

#include "render/PassHelpers.h"
#include "render/Pipelines.h"
#include "render/RtShadowPass.h"
#include "spv/RestirGiBruteForce.comp.h"
#include "spv/RestirGiBruteForce.rgen.h"
#include "spv/RestirGiInitial.comp.h"
#include "spv/RestirGiInitial.rgen.h"
#include "spv/RestirGiSpatial.comp.h"
#include "spv/RestirGiSpatial.rgen.h"
#include "vk/Barriers.h"
#include "vk/VkCheck.h"

namespace lantern::render {

namespace {

constexpr VkDeviceSize kImageTexelBytes = 8;  // RGBA16F
constexpr VkPipelineStageFlags2 kCopy = VK_PIPELINE_STAGE_2_COPY_BIT;
constexpr VkAccessFlags2 kStorageRw =
    VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
// RestirPass's numbers 0-7 + 8 (the GI reservoirs). Binding 5 (restir-di's reservoirs) is
// declared by RestirCommon.glsl but never written or read here: partially bound, empty.
constexpr uint32_t kBindings = 10;

}  // namespace

RestirGiPass::RestirGiPass(const vk::Device& device, const RestirGiPassDesc& desc)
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
    assert(desc.alias.size() == desc.tlas.size());
    m_region = desc.max_width * desc.max_height;
    m_history_regions = uint32_t(desc.images.size());
    assert(m_history_regions + 2 <= LANTERN_RESTIR_REGIONS);
    for (uint32_t i = 0; i < m_history_regions + 2; ++i) {  // + two scratch
        m_regions.emplace_back(
            m_device,
            vk::BufferDesc{VkDeviceSize(m_region) * sizeof(gpu::GiReservoirGpu),
                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
                               VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                           vk::MemoryUse::DeviceLocal});
    }
    if (desc.debug_readback) {
        for (size_t s = 0; s < desc.tlas.size(); ++s)
            m_readback.emplace_back(
                m_device,
                vk::BufferDesc{kImageTexelBytes * m_region * desc.images.size(),
                               VK_BUFFER_USAGE_TRANSFER_DST_BIT, vk::MemoryUse::Readback});
    }
    createLayouts(desc);
    writeSets(desc);
    createPipelines(desc.cache);
}

// As RestirPass: three compute pipelines, or the same sources as the raygen shaders of one
// RT pipeline, which also traces the bounce's closest-hit rays (RayHits::Closest).
void RestirGiPass::createPipelines(VkPipelineCache cache) {
    const VkDevice dev = m_device.handle();
    const VkPipelineLayout layout = m_pipeline_layout.get();
    if (m_path == vk::RayPath::Pipeline) {
        const ShaderCode raygens[kPassCount] = {LANTERN_SHADER(kSpv_RestirGiInitial_rgen),
                                                LANTERN_SHADER(kSpv_RestirGiSpatial_rgen),
                                                LANTERN_SHADER(kSpv_RestirGiBruteForce_rgen)};
        m_rt =
            std::make_unique<ShadowRayPipeline>(m_device, layout, cache, raygens, RayHits::Closest);
        return;
    }
    const ShaderCode shaders[kPassCount] = {LANTERN_SHADER(kSpv_RestirGiInitial_comp),
                                            LANTERN_SHADER(kSpv_RestirGiSpatial_comp),
                                            LANTERN_SHADER(kSpv_RestirGiBruteForce_comp)};
    for (uint32_t p = 0; p < kPassCount; ++p)
        m_compute[p] = createComputePipeline(dev, layout, cache, shaders[p]);
}

void RestirGiPass::createLayouts(const RestirGiPassDesc& desc) {
    const VkDevice dev = m_device.handle();
    const VkShaderStageFlags cs = m_shader_stages;  // the any-hit shaders read 0, 2-4 too
    const uint32_t views = LANTERN_MAX_VIEWS;
    const VkDescriptorSetLayoutBinding bindings[kBindings] = {
        {0, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1, cs, nullptr},
        {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, views, cs, nullptr},
        {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {4, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {5, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, LANTERN_RESTIR_REGIONS, cs, nullptr},
        {6, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {7, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, views, cs, nullptr},
        {8, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, nullptr},
        {9, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, LANTERN_RESTIR_REGIONS, cs, nullptr}};
    const VkDescriptorBindingFlags partial = VK_DESCRIPTOR_BINDING_PARTIALLY_BOUND_BIT;
    const VkDescriptorBindingFlags flags[kBindings] = {0,       partial, 0,       0, 0,
                                                       partial, 0,       partial, 0, partial};
    m_layout = {dev, createSetLayout(dev, bindings, flags)};
    const VkDescriptorSetLayout sets[3] = {desc.scene_layout, desc.gbuffer_layout, m_layout.get()};
    const VkPushConstantRange push{cs, 0, sizeof(gpu::RestirPush)};
    const VkPipelineLayout layout = createPipelineLayout(dev, sets, push);
    m_pipeline_layout = {dev, layout};
}

void RestirGiPass::writeSets(const RestirGiPassDesc& desc) {
    const VkDevice dev = m_device.handle();
    const uint32_t slots = uint32_t(desc.tlas.size());
    const VkDescriptorPoolSize sizes[4] = {
        {VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, slots},
        {VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, LANTERN_MAX_VIEWS * slots},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, (5 + 2 * LANTERN_RESTIR_REGIONS) * slots},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, LANTERN_MAX_VIEWS * slots}};
    const VkDescriptorPool pool_handle = createPool(dev, slots, sizes);
    m_pool = {dev, pool_handle};
    std::vector<VkDescriptorImageInfo> images, motion;
    for (VkImageView v : desc.images)
        images.push_back({VK_NULL_HANDLE, v, VK_IMAGE_LAYOUT_GENERAL});
    for (VkImageView v : desc.motion)
        motion.push_back({desc.sampler, v, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL});
    std::vector<VkDescriptorBufferInfo> regions;
    for (const vk::Buffer& b : m_regions) regions.push_back({b.handle(), 0, VK_WHOLE_SIZE});
    for (uint32_t s = 0; s < slots; ++s) {
        const VkDescriptorSet set = allocateSet(dev, pool_handle, m_layout.get());
        m_sets.push_back(set);
        const VkWriteDescriptorSetAccelerationStructureKHR as = tlasWrite(desc.tlas[s]);
        // Bindings 2, 3, 4, 6 in that order, then 8.
        const VkDescriptorBufferInfo buffers[5] = {{desc.geometries, 0, VK_WHOLE_SIZE},
                                                   {desc.indices, 0, VK_WHOLE_SIZE},
                                                   {desc.vertices, 0, VK_WHOLE_SIZE},
                                                   {desc.alias[s], 0, VK_WHOLE_SIZE},
                                                   {desc.triangles, 0, VK_WHOLE_SIZE}};
        const uint32_t numbers[9] = {0, 1, 2, 3, 4, 6, 7, 9, 8};
        VkWriteDescriptorSet w[9];
        for (uint32_t b = 0; b < 9; ++b) {
            w[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            w[b].dstSet = set;
            w[b].dstBinding = numbers[b];
            w[b].descriptorCount = 1;
            w[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            if (b >= 2 && b <= 5) w[b].pBufferInfo = &buffers[b - 2];
        }
        w[0].pNext = &as;
        w[0].descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
        w[1].descriptorCount = uint32_t(images.size());
        w[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
        w[1].pImageInfo = images.data();
        w[6].descriptorCount = uint32_t(motion.size());
        w[6].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w[6].pImageInfo = motion.data();
        w[7].descriptorCount = uint32_t(regions.size());
        w[7].pBufferInfo = regions.data();
        w[8].pBufferInfo = &buffers[4];
        vkUpdateDescriptorSets(dev, 9, w, 0, nullptr);
    }
}

void RestirGiPass::beginFrame(uint64_t frame) {
    m_frame = frame;
    m_slots.beginFrame(frame, 60);
}

void RestirGiPass::dispatch(VkCommandBuffer cmd, Pass pass, const gpu::RestirPush& push,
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

// Regions: history slot s is region s, scratch A and B after them. The initial pass reads
// the slot (last frame's temporal reservoirs, reprojected: another pixel's, so it may not
// write the slot in the same dispatch) and writes A, which is copied into the slot while the
// first spatial pass reads it and writes B; a second spatial pass writes A again.
void RestirGiPass::record(VkCommandBuffer cmd, uint32_t slot, VkDescriptorSet scene_set,
                          VkDescriptorSet gbuffer_set, uint32_t view, uint32_t view_id,
                          uint32_t width, uint32_t height, const RestirGiSettings& settings,
                          bool read_back) {
    // Earlier passes (other views, the last frame's copy and lighting) are done.
    vk::memoryBarrier(cmd, m_stage | kCopy | m_desc.image_readers,
                      VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT | VK_ACCESS_2_TRANSFER_WRITE_BIT,
                      m_stage, kStorageRw);
    const VkDescriptorSet sets[3] = {scene_set, gbuffer_set, m_sets[slot]};
    vkCmdBindDescriptorSets(cmd, m_bind, m_pipeline_layout.get(), 0, 3, sets, 0, nullptr);
    gpu::RestirPush push{};
    push.view = view;
    push.frame = uint32_t(m_frame);
    push.triangles = m_desc.triangle_count;
    const uint32_t sky = settings.sky ? 0u : LANTERN_RESTIR_GI_NO_SKY;
    if (settings.brute_force) {
        push.flags = sky;
        dispatch(cmd, kBruteForce, push, width, height);
    } else {
        const RestirHistorySlots::Use use = m_slots.acquire(view_id, width, height);
        const uint32_t scratch[2] = {m_history_regions, m_history_regions + 1};
        const uint32_t spatial = std::min(settings.spatial_passes, 2u);
        push.radius = std::max(1.5f, float(LANTERN_RESTIR_RADIUS_1080P) * float(height) / 1080.0f);
        push.flags = sky | (spatial == 0 ? LANTERN_RESTIR_SHADE : 0u);
        if (settings.temporal && use.history && use.slot >= 0)
            push.flags |= LANTERN_RESTIR_TEMPORAL;
        push.in_region = use.slot >= 0 ? uint32_t(use.slot) : 0u;
        push.out_region = scratch[0];
        push.prev_width = use.width;
        push.prev_height = use.height;
        dispatch(cmd, kInitial, push, width, height);
        vk::memoryBarrier(cmd, m_stage, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, m_stage | kCopy,
                          VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_TRANSFER_READ_BIT);
        if (use.slot >= 0) {
            const VkBufferCopy copy{0, 0,
                                    VkDeviceSize(width) * height * sizeof(gpu::GiReservoirGpu)};
            vkCmdCopyBuffer(cmd, m_regions[scratch[0]].handle(),
                            m_regions[uint32_t(use.slot)].handle(), 1, &copy);
        }
        for (uint32_t k = 1; k <= spatial; ++k) {
            push.pass = k;
            push.flags = sky | (k == spatial ? LANTERN_RESTIR_SHADE : 0u);
            push.in_region = scratch[(k - 1) % 2];
            push.out_region = scratch[k % 2];
            if (k == 2)  // A is written again: the copy out of it is done
                vk::memoryBarrier(cmd, m_stage | kCopy, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                  m_stage, kStorageRw);
            dispatch(cmd, kSpatial, push, width, height);
        }
    }
    vk::memoryBarrier(cmd, m_stage, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, m_desc.image_readers,
                      VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    if (read_back && !m_readback.empty()) copyOut(cmd, slot, view, width, height);
}

void RestirGiPass::copyOut(VkCommandBuffer cmd, uint32_t slot, uint32_t view, uint32_t width,
                           uint32_t height) {
    // As RestirPass::copyOut: GENERAL → TRANSFER_SRC for the copy and back.
    vk::ImageTransition t;
    t.image = m_desc.image_handles[view];
    t.range = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    t.src_stage = m_stage | m_desc.image_readers;
    t.src_access = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    t.old_layout = VK_IMAGE_LAYOUT_GENERAL;
    t.dst_stage = kCopy;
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
    t.src_stage = kCopy;
    t.src_access = VK_ACCESS_2_NONE;
    t.old_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    t.dst_stage = m_desc.image_readers | m_stage;
    t.dst_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    t.new_layout = VK_IMAGE_LAYOUT_GENERAL;
    vk::transition(cmd, t);
    vk::memoryBarrier(cmd, kCopy, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_HOST_BIT,
                      VK_ACCESS_2_HOST_READ_BIT);
}

std::vector<glm::vec4> RestirGiPass::readback(uint32_t slot, uint32_t view, uint32_t width,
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
