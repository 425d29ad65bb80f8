// AccelerationStructure: move-only RAII owner of one VkAccelerationStructureKHR and the
// device-local buffer that holds it, built from an AccelerationStructureDesc. Contract:
// created and destroyed on the render thread, and only on a Device whose rayPath() is not
// None (the extension's entry points are null otherwise). One that a frame in flight may
// still trace against goes to that frame's RetireList, like a Buffer. Creation failure is
// a bug (VK_CHECK aborts): sizes come from vkGetAccelerationStructureBuildSizesKHR for
// geometry that already fitted in device memory.
#pragma once

#include <utility>

#include "vk/Resources.h"
#include "vk/VkApi.h"

namespace lantern::vk {

class Device;

struct AccelerationStructureDesc {
    VkAccelerationStructureTypeKHR type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
    VkDeviceSize size = 0;  // accelerationStructureSize of the build sizes query
};

class AccelerationStructure {
public:
    AccelerationStructure() = default;
    AccelerationStructure(const Device& device, const AccelerationStructureDesc& desc);
    ~AccelerationStructure() { reset(); }
    AccelerationStructure(AccelerationStructure&& other) noexcept { *this = std::move(other); }
    AccelerationStructure& operator=(AccelerationStructure&& other) noexcept;
    AccelerationStructure(const AccelerationStructure&) = delete;
    AccelerationStructure& operator=(const AccelerationStructure&) = delete;

    VkAccelerationStructureKHR handle() const { return m_handle; }
    // What a TLAS instance (or a shader) refers to it by.
    VkDeviceAddress address() const { return m_address; }
    VkDeviceSize size() const { return m_buffer.size(); }
    explicit operator bool() const { return m_handle != VK_NULL_HANDLE; }

private:
    void reset();
    VkDevice m_device = VK_NULL_HANDLE;
    // The destroy entry of the device it was made on: VkApi's global entries follow the
    // last device created, which (tests make several) may have no ray tracing.
    PFN_vkDestroyAccelerationStructureKHR m_destroy = nullptr;
    Buffer m_buffer;
    VkAccelerationStructureKHR m_handle = VK_NULL_HANDLE;
    VkDeviceAddress m_address = 0;
};

// The sizes of a build of `info`'s geometry with `primitive_counts` (one per geometry).
VkAccelerationStructureBuildSizesInfoKHR buildSizes(
    const Device& device, const VkAccelerationStructureBuildGeometryInfoKHR& info,
    const uint32_t* primitive_counts);

}  // namespace lantern::vk
