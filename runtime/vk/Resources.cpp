#include "vk/Resources.h"

#include <cassert>

#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::vk {

namespace {

VkDeviceMemory allocate(const Device& device, const VkMemoryRequirements& req,
                        VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred,
                        VkMemoryPropertyFlags* flags_out) {
    uint32_t type = device.findMemoryType(req.memoryTypeBits, required | preferred);
    if (type == UINT32_MAX) type = device.findMemoryType(req.memoryTypeBits, required);
    assert(type != UINT32_MAX && "no memory type for a resource");
    VkPhysicalDeviceMemoryProperties props{};
    vkGetPhysicalDeviceMemoryProperties(device.physical(), &props);
    *flags_out = props.memoryTypes[type].propertyFlags;
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = type;
    VkDeviceMemory memory = VK_NULL_HANDLE;
    VK_CHECK(vkAllocateMemory(device.handle(), &info, nullptr, &memory));
    return memory;
}

}  // namespace

Buffer::Buffer(const Device& device, const BufferDesc& desc) : m_device(device.handle()) {
    assert(desc.size > 0);
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = desc.size;
    info.usage = desc.usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VK_CHECK(vkCreateBuffer(m_device, &info, nullptr, &m_buffer));
    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(m_device, m_buffer, &req);
    VkMemoryPropertyFlags required = 0, preferred = 0;
    switch (desc.memory) {
        case MemoryUse::DeviceLocal:
            preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
            break;
        case MemoryUse::Upload:
            required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
            break;
        case MemoryUse::Readback:
            required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
            preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
            break;
    }
    VkMemoryPropertyFlags flags = 0;
    m_memory = allocate(device, req, required, preferred, &flags);
    VK_CHECK(vkBindBufferMemory(m_device, m_buffer, m_memory, 0));
    m_size = desc.size;
    m_coherent = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
    if (desc.memory != MemoryUse::DeviceLocal) {
        VK_CHECK(vkMapMemory(m_device, m_memory, 0, VK_WHOLE_SIZE, 0, &m_mapped));
    }
}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
    if (this != &other) {
        reset();
        m_device = std::exchange(other.m_device, VK_NULL_HANDLE);
        m_buffer = std::exchange(other.m_buffer, VK_NULL_HANDLE);
        m_memory = std::exchange(other.m_memory, VK_NULL_HANDLE);
        m_size = std::exchange(other.m_size, 0);
        m_mapped = std::exchange(other.m_mapped, nullptr);
        m_coherent = other.m_coherent;
    }
    return *this;
}

void Buffer::invalidate() const {
    if (m_coherent || m_mapped == nullptr) return;
    VkMappedMemoryRange range{VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE};
    range.memory = m_memory;
    range.size = VK_WHOLE_SIZE;
    VK_CHECK(vkInvalidateMappedMemoryRanges(m_device, 1, &range));
}

void Buffer::reset() {
    if (m_buffer != VK_NULL_HANDLE) vkDestroyBuffer(m_device, m_buffer, nullptr);
    if (m_memory != VK_NULL_HANDLE) vkFreeMemory(m_device, m_memory, nullptr);
    m_buffer = VK_NULL_HANDLE;
    m_memory = VK_NULL_HANDLE;
    m_mapped = nullptr;
}

Image::Image(const Device& device, const ImageDesc& desc)
    : m_device(device.handle()), m_desc(desc) {
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = desc.format;
    info.extent = {desc.width, desc.height, 1};
    info.mipLevels = desc.mip_levels;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = desc.usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    VK_CHECK(vkCreateImage(m_device, &info, nullptr, &m_image));
    VkMemoryRequirements req{};
    vkGetImageMemoryRequirements(m_device, m_image, &req);
    VkMemoryPropertyFlags flags = 0;
    m_memory = allocate(device, req, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &flags);
    VK_CHECK(vkBindImageMemory(m_device, m_image, m_memory, 0));
    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = m_image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = desc.format;
    view.subresourceRange = range();
    VK_CHECK(vkCreateImageView(m_device, &view, nullptr, &m_view));
}

Image& Image::operator=(Image&& other) noexcept {
    if (this != &other) {
        reset();
        m_device = std::exchange(other.m_device, VK_NULL_HANDLE);
        m_image = std::exchange(other.m_image, VK_NULL_HANDLE);
        m_view = std::exchange(other.m_view, VK_NULL_HANDLE);
        m_memory = std::exchange(other.m_memory, VK_NULL_HANDLE);
        m_desc = other.m_desc;
    }
    return *this;
}

void Image::reset() {
    if (m_view != VK_NULL_HANDLE) vkDestroyImageView(m_device, m_view, nullptr);
    if (m_image != VK_NULL_HANDLE) vkDestroyImage(m_device, m_image, nullptr);
    if (m_memory != VK_NULL_HANDLE) vkFreeMemory(m_device, m_memory, nullptr);
    m_view = VK_NULL_HANDLE;
    m_image = VK_NULL_HANDLE;
    m_memory = VK_NULL_HANDLE;
}

Sampler::Sampler(const Device& device, const SamplerDesc& desc) : m_device(device.handle()) {
    VkSamplerCreateInfo info{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    info.magFilter = desc.mag_filter;
    info.minFilter = desc.min_filter;
    info.mipmapMode = desc.mip_mode;
    info.addressModeU = desc.address_u;
    info.addressModeV = desc.address_v;
    info.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    info.maxLod = desc.max_lod;
    info.anisotropyEnable = desc.anisotropy > 0.0f ? VK_TRUE : VK_FALSE;
    info.maxAnisotropy = desc.anisotropy > 0.0f ? desc.anisotropy : 1.0f;
    info.compareEnable = desc.compare ? VK_TRUE : VK_FALSE;
    info.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;  // lit when ref <= stored depth
    info.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
    VK_CHECK(vkCreateSampler(m_device, &info, nullptr, &m_sampler));
}

Sampler& Sampler::operator=(Sampler&& other) noexcept {
    if (this != &other) {
        reset();
        m_device = std::exchange(other.m_device, VK_NULL_HANDLE);
        m_sampler = std::exchange(other.m_sampler, VK_NULL_HANDLE);
    }
    return *this;
}

void Sampler::reset() {
    if (m_sampler != VK_NULL_HANDLE) vkDestroySampler(m_device, m_sampler, nullptr);
    m_sampler = VK_NULL_HANDLE;
}

}  // namespace lantern::vk
