#include "render/RtScene.h"

#include <cassert>
#include <cstddef>
#include <cstring>

#include "render/Renderer.h"
#include "shared/Gpu.h"
#include "vk/Barriers.h"
#include "vk/Commands.h"
#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::render {

// The ray shaders read the vertex buffer as floats (shaders/RtAlpha.glsl).
static_assert(sizeof(Vertex) == LANTERN_VERTEX_FLOATS * sizeof(float));
static_assert(offsetof(Vertex, uv0) == LANTERN_VERTEX_UV0 * sizeof(float));
static_assert(offsetof(Vertex, uv1) == LANTERN_VERTEX_UV1 * sizeof(float));

namespace {

VkDeviceSize alignUp(VkDeviceSize v, VkDeviceSize a) {
    return a <= 1 ? v : (v + a - 1) / a * a;
}

// `geometry_base`: the instance's mesh's first entry of the geometry table, which the ray
// shaders read as the custom index (shaders/RtAlpha.glsl).
VkAccelerationStructureInstanceKHR instanceOf(const glm::mat4& world, uint32_t geometry_base,
                                              VkDeviceAddress blas,
                                              uint32_t mask = LANTERN_RT_MASK_SHADOW) {
    VkAccelerationStructureInstanceKHR out{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) out.transform.matrix[r][c] = world[c][r];  // row-major 3x4
    out.instanceCustomIndex = geometry_base & 0xFFFFFFu;
    out.mask = mask;
    out.instanceShaderBindingTableRecordOffset = 0;
    // Shadow rays hit both faces: a wall's back face shadows as its front does.
    out.flags = VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR;
    out.accelerationStructureReference = blas;
    return out;
}

VkAccelerationStructureBuildGeometryInfoKHR topLevelInfo(
    const VkAccelerationStructureGeometryKHR* geometry) {
    VkAccelerationStructureBuildGeometryInfoKHR info{
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
    info.type = VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR;
    info.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_BUILD_BIT_KHR;
    info.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
    info.geometryCount = 1;
    info.pGeometries = geometry;
    return info;
}

VkAccelerationStructureGeometryKHR instancesGeometry(VkDeviceAddress data) {
    VkAccelerationStructureGeometryKHR g{VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
    g.geometryType = VK_GEOMETRY_TYPE_INSTANCES_KHR;
    g.geometry.instances.sType =
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_INSTANCES_DATA_KHR;
    g.geometry.instances.data.deviceAddress = data;
    g.flags = VK_GEOMETRY_OPAQUE_BIT_KHR;
    return g;
}

}  // namespace

RtScene::RtScene(const vk::Device& device, const SceneGpu& scene, uint32_t slots,
                 uint32_t max_dynamic_instances)
    : m_scene(scene), m_max_dynamic(max_dynamic_instances) {
    assert(device.rayPath() != vk::RayPath::None);
    buildBottomLevels(device, scene);
    const auto& statics = scene.staticInstances();
    for (uint32_t i = 0; i < statics.size(); ++i)
        if (m_blas[scene.staticInstanceMesh(i)]) m_static_instances.push_back(i);
    m_capacity = uint32_t(m_static_instances.size()) + max_dynamic_instances;
    const VkAccelerationStructureGeometryKHR geometry = instancesGeometry(0);
    const VkAccelerationStructureBuildGeometryInfoKHR info = topLevelInfo(&geometry);
    const uint32_t count = std::max(m_capacity, 1u);
    const auto sizes = vk::buildSizes(device, info, &count);
    const VkBufferUsageFlags address = VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT;
    m_scratch_align = std::max<VkDeviceSize>(device.info().as_scratch_alignment, 1);
    for (uint32_t s = 0; s < slots; ++s) {
        Slot slot;
        slot.instances = vk::Buffer(
            device, {sizeof(VkAccelerationStructureInstanceKHR) * count,
                     VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR | address,
                     vk::MemoryUse::Upload});
        slot.scratch = vk::Buffer(
            device, {sizes.buildScratchSize + m_scratch_align,
                     VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | address, vk::MemoryUse::DeviceLocal});
        slot.scene_instances = vk::Buffer(
            device,
            {sizeof(uint32_t) * count, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
        slot.tlas = vk::AccelerationStructure(device, {VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR,
                                                       sizes.accelerationStructureSize});
        // The static instances never change: written once per slot.
        auto* out = static_cast<VkAccelerationStructureInstanceKHR*>(slot.instances.mapped());
        auto* index = static_cast<uint32_t*>(slot.scene_instances.mapped());
        for (size_t k = 0; k < m_static_instances.size(); ++k) {
            const uint32_t i = m_static_instances[k];
            const uint32_t mesh = scene.staticInstanceMesh(i);
            out[k] = instanceOf(statics[i].world, m_geometry_base[mesh], m_blas[mesh].address());
            index[k] = i;
        }
        m_slots.push_back(std::move(slot));
    }
}

// Every mesh's BLAS in one submission, each with its own part of one scratch buffer;
// the GPU is waited for before the scratch goes (load time, like the scene's uploads).
void RtScene::buildBottomLevels(const vk::Device& device, const SceneGpu& scene) {
    const VkDeviceAddress vertices = scene.vertices().deviceAddress();
    const VkDeviceAddress indices = scene.indices().deviceAddress();
    const uint32_t meshes = scene.meshCount();
    std::vector<std::vector<VkAccelerationStructureGeometryKHR>> geometries(meshes);
    std::vector<std::vector<VkAccelerationStructureBuildRangeInfoKHR>> ranges(meshes);
    std::vector<VkAccelerationStructureBuildGeometryInfoKHR> infos;
    std::vector<const VkAccelerationStructureBuildRangeInfoKHR*> range_ptrs;
    std::vector<VkDeviceSize> scratch_offsets;
    VkDeviceSize scratch_total = 0;
    const VkDeviceSize align = std::max<VkDeviceSize>(device.info().as_scratch_alignment, 1);
    m_blas.resize(meshes);
    m_geometry_base.assign(meshes, 0);
    std::vector<gpu::RtGeometryGpu> table;
    for (uint32_t mesh = 0; mesh < meshes; ++mesh) {
        m_geometry_base[mesh] = uint32_t(table.size());
        for (const DrawItem& d : scene.meshDraws(mesh)) {
            if (d.alpha_mode == AlphaMode::Blend) {
                ++m_stats.skipped_blended;
                continue;
            }
            VkAccelerationStructureGeometryKHR g{
                VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR};
            g.geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
            // Masked geometry is the only non-opaque kind: rays alpha-test it (any-hit or
            // ray-query candidates), the rest never runs a shader.
            const bool masked = d.alpha_mode == AlphaMode::Mask;
            g.flags = masked ? 0 : VK_GEOMETRY_OPAQUE_BIT_KHR;
            m_stats.masked_geometries += masked ? 1 : 0;
            table.push_back({d.first_index, uint32_t(d.vertex_offset), d.material, 0});
            auto& t = g.geometry.triangles;
            t.sType = VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR;
            t.vertexFormat = VK_FORMAT_R32G32B32_SFLOAT;  // Vertex::position, first member
            // The primitive's vertices start at its offset: a driver may read maxVertex + 1
            // of them from there (lavapipe does), so the bound is what is left after it.
            t.vertexData.deviceAddress = vertices + VkDeviceSize(d.vertex_offset) * sizeof(Vertex);
            t.vertexStride = sizeof(Vertex);
            t.maxVertex = scene.vertexCount() - 1 - uint32_t(d.vertex_offset);
            t.indexType = VK_INDEX_TYPE_UINT32;
            t.indexData.deviceAddress = indices;
            geometries[mesh].push_back(g);
            ranges[mesh].push_back(
                {d.index_count / 3, d.first_index * uint32_t(sizeof(uint32_t)), 0, 0});
            m_stats.blas_triangles += d.index_count / 3;
        }
        if (geometries[mesh].empty()) continue;
        VkAccelerationStructureBuildGeometryInfoKHR info{
            VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR};
        info.type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
        info.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
        info.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
        info.geometryCount = uint32_t(geometries[mesh].size());
        info.pGeometries = geometries[mesh].data();
        std::vector<uint32_t> counts;
        for (const auto& r : ranges[mesh]) counts.push_back(r.primitiveCount);
        const auto sizes = vk::buildSizes(device, info, counts.data());
        m_blas[mesh] = vk::AccelerationStructure(
            device,
            {VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR, sizes.accelerationStructureSize});
        info.dstAccelerationStructure = m_blas[mesh].handle();
        scratch_offsets.push_back(scratch_total);
        scratch_total += alignUp(sizes.buildScratchSize, align);
        infos.push_back(info);
        range_ptrs.push_back(ranges[mesh].data());
        ++m_stats.blas_count;
        m_stats.blas_bytes += sizes.accelerationStructureSize;
    }
    // At least one entry: a descriptor cannot name an empty buffer.
    if (table.empty()) table.push_back({});
    m_geometries = vk::Buffer(device, {table.size() * sizeof(gpu::RtGeometryGpu),
                                       VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, vk::MemoryUse::Upload});
    std::memcpy(m_geometries.mapped(), table.data(), table.size() * sizeof(gpu::RtGeometryGpu));
    if (infos.empty()) return;
    vk::Buffer scratch(
        device, {scratch_total + align,
                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                 vk::MemoryUse::DeviceLocal});
    const VkDeviceAddress base = alignUp(scratch.deviceAddress(), align);
    for (size_t i = 0; i < infos.size(); ++i)
        infos[i].scratchData.deviceAddress = base + scratch_offsets[i];
    vk::ImmediateCommands commands(device);
    commands.run([&](VkCommandBuffer cmd) {
        vkCmdBuildAccelerationStructuresKHR(cmd, uint32_t(infos.size()), infos.data(),
                                            range_ptrs.data());
    });
}

uint32_t RtScene::recordBuild(VkCommandBuffer cmd, uint32_t slot_index,
                              std::span<const DynamicInstance> dynamic,
                              VkPipelineStageFlags2 reader, bool primary) {
    Slot& slot = m_slots[slot_index];
    auto* out = static_cast<VkAccelerationStructureInstanceKHR*>(slot.instances.mapped());
    auto* index = static_cast<uint32_t*>(slot.scene_instances.mapped());
    const uint32_t statics = uint32_t(m_scene.staticInstances().size());
    uint32_t n = uint32_t(m_static_instances.size());
    for (size_t i = 0; i < dynamic.size() && i < m_max_dynamic; ++i) {
        const DynamicInstance& d = dynamic[i];
        if (!(d.cast_shadow || primary) || d.mesh >= m_blas.size() || !m_blas[d.mesh]) continue;
        index[n] = statics + uint32_t(i);  // the renderer's instance buffer: statics, then these
        out[n++] = instanceOf(d.world, m_geometry_base[d.mesh], m_blas[d.mesh].address(),
                              d.cast_shadow ? LANTERN_RT_MASK_SHADOW : LANTERN_RT_MASK_PRIMARY);
    }
    // The BLASes were built by an earlier submission: its build writes before this read.
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                      VK_ACCESS_2_ACCELERATION_STRUCTURE_WRITE_BIT_KHR,
                      VK_PIPELINE_STAGE_2_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                      VK_ACCESS_2_ACCELERATION_STRUCTURE_READ_BIT_KHR);
    const VkAccelerationStructureGeometryKHR geometry =
        instancesGeometry(slot.instances.deviceAddress());
    VkAccelerationStructureBuildGeometryInfoKHR info = topLevelInfo(&geometry);
    info.dstAccelerationStructure = slot.tlas.handle();
    info.scratchData.deviceAddress = alignUp(slot.scratch.deviceAddress(), m_scratch_align);
    const VkAccelerationStructureBuildRangeInfoKHR range{n, 0, 0, 0};
    const VkAccelerationStructureBuildRangeInfoKHR* ranges = &range;
    vkCmdBuildAccelerationStructuresKHR(cmd, 1, &info, &ranges);
    vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                      VK_ACCESS_2_ACCELERATION_STRUCTURE_WRITE_BIT_KHR, reader,
                      VK_ACCESS_2_ACCELERATION_STRUCTURE_READ_BIT_KHR);
    return n;
}

}  // namespace lantern::render
