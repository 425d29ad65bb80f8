// RtScene: the scene's acceleration structures for the rt-shadows tier. One BLAS per mesh,
// built once into persistent device memory when the renderer starts; one TLAS per frame
// slot, rebuilt every frame from the static instances and that frame's dynamic ones
// (players and fireflies move), shared by every view of the frame.
//
// What is in it: every opaque primitive as opaque geometry, every alpha-masked one as
// non-opaque geometry (no VK_GEOMETRY_OPAQUE_BIT_KHR: the shadow rays alpha-test it, so a
// leaf's holes let light through as in the shadow map), and no alpha-blended one (water
// and lantern glass let the light through: the raster tier's shadow map cuts them out at
// alpha 0.5, which keeps little of them either). Instances that cast no shadow
// (fireflies) are left out.
//
// The alpha test's inputs: a geometry table (gpu::RtGeometryGpu: first index, vertex
// offset, material per BLAS geometry, every mesh's geometries in BLAS order), built once
// with the BLASes; an instance's custom index is its mesh's first entry, so a hit's entry
// is custom index + geometry index. The shaders read the scene's vertex and index buffers
// as storage buffers beside it.
//
// Rebuilt, not refit: the instance count changes from frame to frame (fireflies are
// caught, players join), which a refit cannot follow, and a TLAS of a few hundred
// instances builds in well under a millisecond.
//
// Contract: render thread only; built on a Device whose rayPath() is not None. A slot's
// TLAS, instance buffer and scratch are reused only after that slot's fence signalled
// (Renderer's frame slots), so recordBuild needs no barrier before it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "render/SceneGpu.h"
#include "vk/AccelerationStructure.h"
#include "vk/Resources.h"

namespace lantern::vk {
class Device;
}

namespace lantern::render {

struct DynamicInstance;

struct RtSceneStats {
    uint32_t blas_count = 0;
    uint64_t blas_bytes = 0;
    uint32_t blas_triangles = 0;
    uint32_t skipped_blended = 0;    // primitives left out of the BLASes
    uint32_t masked_geometries = 0;  // non-opaque ones, alpha-tested by the rays
};

class RtScene {
public:
    RtScene(const vk::Device& device, const SceneGpu& scene, uint32_t slots,
            uint32_t max_dynamic_instances);
    RtScene(const RtScene&) = delete;
    RtScene& operator=(const RtScene&) = delete;

    // Writes slot `slot`'s instances (static, then `dynamic` that cast shadows; with
    // `primary` — ray-traced primary visibility — the others too, under instance mask
    // LANTERN_RT_MASK_PRIMARY, which shadow rays leave out), records the TLAS build and the
    // barrier that makes it visible to the ray shaders at `reader`. Returns the instance count.
    uint32_t recordBuild(VkCommandBuffer cmd, uint32_t slot,
                         std::span<const DynamicInstance> dynamic, VkPipelineStageFlags2 reader,
                         bool primary = false);
    VkAccelerationStructureKHR tlas(uint32_t slot) const { return m_slots[slot].tlas.handle(); }
    // Per TLAS instance of slot `slot` (a hit's instance id), its index in the renderer's
    // instance buffer (static instances, then the frame's dynamic ones): a storage buffer of
    // uints, host-written by recordBuild.
    VkBuffer sceneInstances(uint32_t slot) const { return m_slots[slot].scene_instances.handle(); }
    const RtSceneStats& stats() const { return m_stats; }
    // The geometry table (gpu::RtGeometryGpu), a storage buffer of at least one entry.
    VkBuffer geometryTable() const { return m_geometries.handle(); }

private:
    struct Slot {
        vk::Buffer instances;  // VkAccelerationStructureInstanceKHR, host-written
        vk::Buffer scratch;
        vk::Buffer scene_instances;  // per TLAS instance, its instance buffer index
        vk::AccelerationStructure tlas;
    };
    void buildBottomLevels(const vk::Device& device, const SceneGpu& scene);

    const SceneGpu& m_scene;
    std::vector<vk::AccelerationStructure> m_blas;  // per mesh; empty: nothing to trace
    std::vector<uint32_t> m_geometry_base;          // per mesh, its first table entry
    vk::Buffer m_geometries;                        // gpu::RtGeometryGpu per BLAS geometry
    std::vector<uint32_t> m_static_instances;       // static instance indices with a BLAS
    std::vector<Slot> m_slots;
    uint32_t m_capacity = 0;
    uint32_t m_max_dynamic = 0;
    VkDeviceSize m_scratch_align = 1;
    RtSceneStats m_stats;
};

}  // namespace lantern::render
