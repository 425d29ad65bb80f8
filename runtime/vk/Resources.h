// Buffer, Image, Sampler: move-only RAII owners of one Vulkan object and its memory,
// built from ...Desc structs with sensible defaults. Contract: created on the main
// (render) thread; destroyed there too, but only once the GPU is done with them:
// a resource a frame in flight may still read is handed to that frame's RetireList
// (vk/RetireList.h) instead of being destroyed in place.
// Failure: the constructors treat a failed create/allocate as a bug (VK_CHECK aborts);
// Buffer::create() and Image::create() return it as an error instead, for load-time
// resources whose size an asset decides ("cannot allocate 256 MiB of device memory:
// VK_ERROR_OUT_OF_DEVICE_MEMORY"); a failed create leaves nothing behind.
#pragma once

#include <cstdint>
#include <utility>

#include "core/Result.h"
#include "vk/VkApi.h"

namespace lantern::vk {

class Device;

enum class MemoryUse {
    DeviceLocal,  // GPU only
    Upload,       // host-visible, coherent, persistently mapped: CPU writes, GPU reads
    Readback,     // host-visible, cached when the device has it, persistently mapped
};

struct BufferDesc {
    VkDeviceSize size = 0;
    VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
    MemoryUse memory = MemoryUse::DeviceLocal;
};

// What a fallible creation step ran into; result < 0 means it failed.
struct CreateFailure {
    VkResult result = VK_SUCCESS;
    const char* step = "";   // the Vulkan call
    VkDeviceSize bytes = 0;  // what was asked for, for the message
    bool host_visible = false;
};

class Buffer {
public:
    Buffer() = default;
    Buffer(const Device& device, const BufferDesc& desc);
    static Result<Buffer> create(const Device& device, const BufferDesc& desc);
    ~Buffer() { reset(); }
    Buffer(Buffer&& other) noexcept { *this = std::move(other); }
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    VkBuffer handle() const { return m_buffer; }
    VkDeviceSize size() const { return m_size; }
    void* mapped() const { return m_mapped; }
    bool coherent() const { return m_coherent; }
    // Needs VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT (and bufferDeviceAddress enabled).
    VkDeviceAddress deviceAddress() const;
    // For Readback memory that is not coherent: make GPU writes visible to the CPU.
    void invalidate() const;
    explicit operator bool() const { return m_buffer != VK_NULL_HANDLE; }

private:
    CreateFailure init(const Device& device, const BufferDesc& desc);
    void reset();
    VkDevice m_device = VK_NULL_HANDLE;
    VkBuffer m_buffer = VK_NULL_HANDLE;
    VkDeviceMemory m_memory = VK_NULL_HANDLE;
    VkDeviceSize m_size = 0;
    void* m_mapped = nullptr;
    bool m_coherent = true;
};

struct ImageDesc {
    uint32_t width = 1;
    uint32_t height = 1;
    uint32_t mip_levels = 1;
    VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
    VkImageUsageFlags usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
    // The view's format when it differs (e.g. an sRGB view of a UNORM image, so shaders
    // write encoded colour while copies move the bytes as they are); UNDEFINED: `format`.
    VkFormat view_format = VK_FORMAT_UNDEFINED;
};

class Image {
public:
    Image() = default;
    Image(const Device& device, const ImageDesc& desc);
    static Result<Image> create(const Device& device, const ImageDesc& desc);
    ~Image() { reset(); }
    Image(Image&& other) noexcept { *this = std::move(other); }
    Image& operator=(Image&& other) noexcept;
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;

    VkImage handle() const { return m_image; }
    VkImageView view() const { return m_view; }
    const ImageDesc& desc() const { return m_desc; }
    VkImageSubresourceRange range() const { return {m_desc.aspect, 0, m_desc.mip_levels, 0, 1}; }
    explicit operator bool() const { return m_image != VK_NULL_HANDLE; }

private:
    CreateFailure init(const Device& device, const ImageDesc& desc);
    void reset();
    VkDevice m_device = VK_NULL_HANDLE;
    VkImage m_image = VK_NULL_HANDLE;
    VkImageView m_view = VK_NULL_HANDLE;
    VkDeviceMemory m_memory = VK_NULL_HANDLE;
    ImageDesc m_desc;
};

struct SamplerDesc {
    VkFilter mag_filter = VK_FILTER_LINEAR;
    VkFilter min_filter = VK_FILTER_LINEAR;
    VkSamplerMipmapMode mip_mode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
    VkSamplerAddressMode address_u = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    VkSamplerAddressMode address_v = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    float max_lod = VK_LOD_CLAMP_NONE;
    float anisotropy = 0.0f;  // 0 = off
    bool compare = false;     // depth compare (shadow maps)
};

class Sampler {
public:
    Sampler() = default;
    Sampler(const Device& device, const SamplerDesc& desc);
    ~Sampler() { reset(); }
    Sampler(Sampler&& other) noexcept { *this = std::move(other); }
    Sampler& operator=(Sampler&& other) noexcept;
    Sampler(const Sampler&) = delete;
    Sampler& operator=(const Sampler&) = delete;
    VkSampler handle() const { return m_sampler; }

private:
    void reset();
    VkDevice m_device = VK_NULL_HANDLE;
    VkSampler m_sampler = VK_NULL_HANDLE;
};

}  // namespace lantern::vk
