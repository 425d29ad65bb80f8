#include "vk/AccelerationStructure.h"

#include <cassert>

#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::vk {

AccelerationStructure::AccelerationStructure(const Device& device,
                                             const AccelerationStructureDesc& desc)
    : m_device(device.handle()), m_destroy(vkDestroyAccelerationStructureKHR) {
    assert(device.rayPath() != RayPath::None && desc.size > 0);
    m_buffer = Buffer(device, {desc.size,
                               VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR |
                                   VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                               MemoryUse::DeviceLocal});
    VkAccelerationStructureCreateInfoKHR info{
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_CREATE_INFO_KHR};
    info.buffer = m_buffer.handle();
    info.size = desc.size;
    info.type = desc.type;
    VK_CHECK(vkCreateAccelerationStructureKHR(m_device, &info, nullptr, &m_handle));
    VkAccelerationStructureDeviceAddressInfoKHR address{
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_DEVICE_ADDRESS_INFO_KHR};
    address.accelerationStructure = m_handle;
    m_address = vkGetAccelerationStructureDeviceAddressKHR(m_device, &address);
}

AccelerationStructure& AccelerationStructure::operator=(AccelerationStructure&& other) noexcept {
    if (this != &other) {
        reset();
        m_device = std::exchange(other.m_device, VK_NULL_HANDLE);
        m_destroy = std::exchange(other.m_destroy, nullptr);
        m_buffer = std::move(other.m_buffer);
        m_handle = std::exchange(other.m_handle, VK_NULL_HANDLE);
        m_address = std::exchange(other.m_address, 0);
    }
    return *this;
}

void AccelerationStructure::reset() {
    // The structure before the memory it lives in.
    if (m_handle != VK_NULL_HANDLE) m_destroy(m_device, m_handle, nullptr);
    m_handle = VK_NULL_HANDLE;
    m_address = 0;
    m_buffer = Buffer();
}

VkAccelerationStructureBuildSizesInfoKHR buildSizes(
    const Device& device, const VkAccelerationStructureBuildGeometryInfoKHR& info,
    const uint32_t* primitive_counts) {
    VkAccelerationStructureBuildSizesInfoKHR sizes{
        VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR};
    vkGetAccelerationStructureBuildSizesKHR(device.handle(),
                                            VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &info,
                                            primitive_counts, &sizes);
    return sizes;
}

}  // namespace lantern::vk
