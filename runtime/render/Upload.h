// Upload helpers for load time: copy CPU data into device-local buffers and images
// through a staging buffer. Contract: render thread, load time only (they wait).
// uploadBuffer() and uploadTexture() carry asset data of any size, so a failed
// allocation (of the resource or its staging buffer) is returned as an error for the
// caller to name the asset in; on error nothing is left allocated.
#pragma once

#include <cstddef>

#include "core/Result.h"
#include "vk/Resources.h"

namespace lantern::vk {
class Device;
class ImmediateCommands;
}  // namespace lantern::vk

namespace lantern::render {

Result<vk::Buffer> uploadBuffer(const vk::Device& device, vk::ImmediateCommands& commands,
                                const void* data, size_t size, VkBufferUsageFlags usage);

// Uploads RGBA8 pixels into mip 0 and builds the rest of the chain by blits.
// The image ends in SHADER_READ_ONLY_OPTIMAL.
Result<vk::Image> uploadTexture(const vk::Device& device, vk::ImmediateCommands& commands,
                                const uint8_t* rgba, uint32_t width, uint32_t height, bool srgb);

// Uploads pre-built mips (each `bytes_per_texel` wide texels, tightly packed).
vk::Image uploadMips(const vk::Device& device, vk::ImmediateCommands& commands, VkFormat format,
                     uint32_t width, uint32_t height, const void* const* mips, uint32_t mip_count,
                     uint32_t bytes_per_texel);

uint32_t mipCount(uint32_t width, uint32_t height);

}  // namespace lantern::render
