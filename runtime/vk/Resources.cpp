#include "vk/Resources.h"

#include <cassert>
#include <cstdio>
#include <string>
#include <string_view>

#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::vk {

namespace {

// The memory for `req`, of a type with `required` (and `preferred` if there is one).
// VK_ERROR_OUT_OF_DEVICE_MEMORY also when the device's simulated limit says so.
VkResult allocate(const Device& device, const VkMemoryRequirements& req,
                  VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred,
                  VkMemoryPropertyFlags* flags_out, VkDeviceMemory* memory,
                  bool device_address = false) {
    const uint32_t best = device.findMemoryType(req.memoryTypeBits, required | preferred);
    const uint32_t fallback = device.findMemoryType(req.memoryTypeBits, required);
    const uint32_t type = best != UINT32_MAX ? best : fallback;
    assert(type != UINT32_MAX && "no memory type for a resource");
    if (type == UINT32_MAX) return VK_ERROR_FEATURE_NOT_PRESENT;
    VkPhysicalDeviceMemoryProperties props{};
    vkGetPhysicalDeviceMemoryProperties(device.physical(), &props);
    const uint64_t limit = device.simulatedAllocationLimit();
    if (limit != 0 && req.size > limit) return VK_ERROR_OUT_OF_DEVICE_MEMORY;
    VkMemoryAllocateInfo info{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    info.allocationSize = req.size;
    info.memoryTypeIndex = type;
    // Acceleration structure inputs, storage and scratch are found by address.
    VkMemoryAllocateFlagsInfo address{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO};
    address.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
    if (device_address) info.pNext = &address;
    VkResult r = vkAllocateMemory(device.handle(), &info, nullptr, memory);
    // A preferred heap can be small (a GPU's host-visible VRAM window without resizable
    // BAR is 256 MiB): when it is full, the required kind of memory elsewhere will do.
    if (r < 0 && type != fallback && fallback != UINT32_MAX) {
        info.memoryTypeIndex = fallback;
        r = vkAllocateMemory(device.handle(), &info, nullptr, memory);
        if (r >= 0) *flags_out = props.memoryTypes[fallback].propertyFlags;
        return r;
    }
    *flags_out = props.memoryTypes[type].propertyFlags;
    return r;
}

std::string sizeText(VkDeviceSize bytes) {
    constexpr double kMiB = 1024.0 * 1024.0;
    char text[48];
    if (bytes >= (VkDeviceSize(1) << 20) && bytes % (VkDeviceSize(1) << 20) == 0) {
        std::snprintf(text, sizeof text, "%llu MiB", static_cast<unsigned long long>(bytes >> 20));
    } else if (bytes >= (VkDeviceSize(1) << 20)) {
        std::snprintf(text, sizeof text, "%.1f MiB", double(bytes) / kMiB);
    } else if (bytes >= 1024) {
        std::snprintf(text, sizeof text, "%.1f KiB", double(bytes) / 1024.0);
    } else {
        std::snprintf(text, sizeof text, "%llu bytes", static_cast<unsigned long long>(bytes));
    }
    return text;
}

// "cannot allocate 256 MiB of device memory: VK_ERROR_OUT_OF_DEVICE_MEMORY".
Error describe(const CreateFailure& f) {
    const std::string result = resultName(f.result);
    if (std::string_view(f.step) == "vkAllocateMemory") {
        return makeError("cannot allocate " + sizeText(f.bytes) + " of " +
                         (f.host_visible ? "host-visible" : "device") + " memory: " + result);
    }
    return makeError(std::string(f.step) + " failed for " + sizeText(f.bytes) + ": " + result);
}

}  // namespace

CreateFailure Buffer::init(const Device& device, const BufferDesc& desc) {
    assert(desc.size > 0);
    m_device = device.handle();
    const bool host_visible = desc.memory != MemoryUse::DeviceLocal;
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.size = desc.size;
    info.usage = desc.usage;
    info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    if (VkResult r = vkCreateBuffer(m_device, &info, nullptr, &m_buffer); r < 0)
        return {r, "vkCreateBuffer", desc.size, host_visible};
    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(m_device, m_buffer, &req);
    VkMemoryPropertyFlags required = 0, preferred = 0;
    switch (desc.memory) {
        case MemoryUse::DeviceLocal:
            preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
            break;
        case MemoryUse::Upload:
            // The CPU only writes these (per-frame views, lights, clusters) and shaders read
            // them at every pixel: VRAM the CPU can map beats system memory over PCIe.
            required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
            preferred = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
            break;
        case MemoryUse::Readback:
            required = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT;
            preferred = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
            break;
    }
    VkMemoryPropertyFlags flags = 0;
    const bool address = (desc.usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) != 0;
    if (VkResult r = allocate(device, req, required, preferred, &flags, &m_memory, address); r < 0)
        return {r, "vkAllocateMemory", req.size, host_visible};
    if (VkResult r = vkBindBufferMemory(m_device, m_buffer, m_memory, 0); r < 0)
        return {r, "vkBindBufferMemory", req.size, host_visible};
    m_size = desc.size;
    m_coherent = (flags & VK_MEMORY_PROPERTY_HOST_COHERENT_BIT) != 0;
    if (host_visible) {
        if (VkResult r = vkMapMemory(m_device, m_memory, 0, VK_WHOLE_SIZE, 0, &m_mapped); r < 0)
            return {r, "vkMapMemory", req.size, host_visible};
    }
    return {};
}

Buffer::Buffer(const Device& device, const BufferDesc& desc) {
    if (const CreateFailure f = init(device, desc); f.result < 0)
        failCheck(f.step, f.result, __FILE__, __LINE__);
}

Result<Buffer> Buffer::create(const Device& device, const BufferDesc& desc) {
    Buffer buffer;
    if (const CreateFailure f = buffer.init(device, desc); f.result < 0) return describe(f);
    return buffer;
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

VkDeviceAddress Buffer::deviceAddress() const {
    VkBufferDeviceAddressInfo info{VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO};
    info.buffer = m_buffer;
    return vkGetBufferDeviceAddress(m_device, &info);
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

CreateFailure Image::init(const Device& device, const ImageDesc& desc) {
    m_device = device.handle();
    m_desc = desc;
    const VkDeviceSize texels = VkDeviceSize(desc.width) * desc.height;
    VkImageCreateInfo info{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
    info.imageType = VK_IMAGE_TYPE_2D;
    info.format = desc.format;
    if (desc.view_format != VK_FORMAT_UNDEFINED && desc.view_format != desc.format)
        info.flags |= VK_IMAGE_CREATE_MUTABLE_FORMAT_BIT;
    info.extent = {desc.width, desc.height, 1};
    info.mipLevels = desc.mip_levels;
    info.arrayLayers = 1;
    info.samples = VK_SAMPLE_COUNT_1_BIT;
    info.tiling = VK_IMAGE_TILING_OPTIMAL;
    info.usage = desc.usage;
    info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
    if (VkResult r = vkCreateImage(m_device, &info, nullptr, &m_image); r < 0)
        return {r, "vkCreateImage", texels * 4, false};
    VkMemoryRequirements req{};
    vkGetImageMemoryRequirements(m_device, m_image, &req);
    VkMemoryPropertyFlags flags = 0;
    if (VkResult r =
            allocate(device, req, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, &flags, &m_memory);
        r < 0)
        return {r, "vkAllocateMemory", req.size, false};
    if (VkResult r = vkBindImageMemory(m_device, m_image, m_memory, 0); r < 0)
        return {r, "vkBindImageMemory", req.size, false};
    VkImageViewCreateInfo view{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = m_image;
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = desc.view_format != VK_FORMAT_UNDEFINED ? desc.view_format : desc.format;
    view.subresourceRange = range();
    if (VkResult r = vkCreateImageView(m_device, &view, nullptr, &m_view); r < 0)
        return {r, "vkCreateImageView", req.size, false};
    return {};
}

Image::Image(const Device& device, const ImageDesc& desc) {
    if (const CreateFailure f = init(device, desc); f.result < 0)
        failCheck(f.step, f.result, __FILE__, __LINE__);
}

Result<Image> Image::create(const Device& device, const ImageDesc& desc) {
    Image image;
    if (const CreateFailure f = image.init(device, desc); f.result < 0) return describe(f);
    return image;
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
