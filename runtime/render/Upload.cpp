#include "render/Upload.h"

#include <algorithm>
#include <cstring>
#include <vector>

#include "vk/Barriers.h"
#include "vk/Commands.h"
#include "vk/Device.h"

namespace lantern::render {

uint32_t mipCount(uint32_t width, uint32_t height) {
    uint32_t levels = 1;
    while ((std::max(width, height) >> levels) > 0) ++levels;
    return levels;
}

Result<vk::Buffer> uploadBuffer(const vk::Device& device, vk::ImmediateCommands& commands,
                                const void* data, size_t size, VkBufferUsageFlags usage) {
    const size_t padded = std::max<size_t>(size, 16);
    auto buffer = vk::Buffer::create(device, {padded, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT});
    if (!buffer) return makeError(buffer.error());
    auto staging = vk::Buffer::create(
        device, {padded, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, vk::MemoryUse::Upload});
    if (!staging) return makeError("staging: " + staging.error());
    if (size > 0) std::memcpy(staging->mapped(), data, size);
    commands.run([&](VkCommandBuffer cmd) {
        VkBufferCopy copy{0, 0, padded};
        vkCmdCopyBuffer(cmd, staging->handle(), buffer->handle(), 1, &copy);
        vk::memoryBarrier(cmd, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                          VK_PIPELINE_STAGE_2_VERTEX_INPUT_BIT |
                              VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT |
                              VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                          VK_ACCESS_2_MEMORY_READ_BIT);
    });
    return std::move(buffer.value());
}

namespace {

void generateMips(VkCommandBuffer cmd, VkImage image, uint32_t width, uint32_t height,
                  uint32_t levels) {
    for (uint32_t level = 1; level < levels; ++level) {
        vk::ImageTransition src;
        src.image = image;
        src.range = {VK_IMAGE_ASPECT_COLOR_BIT, level - 1, 1, 0, 1};
        src.src_stage = VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT;
        src.src_access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        src.old_layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        src.dst_stage = VK_PIPELINE_STAGE_2_BLIT_BIT;
        src.dst_access = VK_ACCESS_2_TRANSFER_READ_BIT;
        src.new_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        vk::transition(cmd, src);
        VkImageBlit blit{};
        blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level - 1, 0, 1};
        blit.srcOffsets[1] = {int32_t(std::max(width >> (level - 1), 1u)),
                              int32_t(std::max(height >> (level - 1), 1u)), 1};
        blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, 0, 1};
        blit.dstOffsets[1] = {int32_t(std::max(width >> level, 1u)),
                              int32_t(std::max(height >> level, 1u)), 1};
        vkCmdBlitImage(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, VK_FILTER_LINEAR);
    }
    // Every level but the last is TRANSFER_SRC now; the last is TRANSFER_DST.
    vk::ImageTransition to_read;
    to_read.image = image;
    to_read.src_stage = VK_PIPELINE_STAGE_2_BLIT_BIT | VK_PIPELINE_STAGE_2_COPY_BIT;
    to_read.src_access = VK_ACCESS_2_TRANSFER_WRITE_BIT | VK_ACCESS_2_TRANSFER_READ_BIT;
    to_read.dst_stage = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
    to_read.dst_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
    to_read.new_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    VkImageMemoryBarrier2 barriers[2];
    uint32_t count = 0;
    if (levels > 1) {
        to_read.range = {VK_IMAGE_ASPECT_COLOR_BIT, 0, levels - 1, 0, 1};
        to_read.old_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        barriers[count++] = vk::toBarrier(to_read);
    }
    to_read.range = {VK_IMAGE_ASPECT_COLOR_BIT, levels - 1, 1, 0, 1};
    to_read.old_layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    barriers[count++] = vk::toBarrier(to_read);
    vk::imageBarriers(cmd, barriers, count);
}

// A fresh image, every level, made ready for copies into it.
vk::ImageTransition toTransferDst(const vk::Image& image) {
    vk::ImageTransition t;
    t.image = image.handle();
    t.range = image.range();
    t.dst_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
    t.dst_access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
    t.new_layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    return t;
}

}  // namespace

Result<vk::Image> uploadTexture(const vk::Device& device, vk::ImmediateCommands& commands,
                                const uint8_t* rgba, uint32_t width, uint32_t height, bool srgb) {
    const uint32_t levels = mipCount(width, height);
    vk::ImageDesc desc;
    desc.width = width;
    desc.height = height;
    desc.mip_levels = levels;
    desc.format = srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
    desc.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                 VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
    auto image = vk::Image::create(device, desc);
    if (!image) return makeError(image.error());
    const size_t bytes = size_t(width) * height * 4;
    auto staging = vk::Buffer::create(
        device, {bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, vk::MemoryUse::Upload});
    if (!staging) return makeError("staging: " + staging.error());
    std::memcpy(staging->mapped(), rgba, bytes);
    commands.run([&](VkCommandBuffer cmd) {
        vk::ImageTransition t = toTransferDst(*image);
        vk::transition(cmd, t);
        VkBufferImageCopy copy{};
        copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        copy.imageExtent = {width, height, 1};
        vkCmdCopyBufferToImage(cmd, staging->handle(), image->handle(),
                               VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
        generateMips(cmd, image->handle(), width, height, levels);
    });
    return std::move(image.value());
}

vk::Image uploadMips(const vk::Device& device, vk::ImmediateCommands& commands, VkFormat format,
                     uint32_t width, uint32_t height, const void* const* mips, uint32_t mip_count,
                     uint32_t bytes_per_texel) {
    vk::ImageDesc desc;
    desc.width = width;
    desc.height = height;
    desc.mip_levels = mip_count;
    desc.format = format;
    vk::Image image(device, desc);
    size_t total = 0;
    std::vector<size_t> offsets;
    for (uint32_t i = 0; i < mip_count; ++i) {
        offsets.push_back(total);
        total += size_t(std::max(width >> i, 1u)) * std::max(height >> i, 1u) * bytes_per_texel;
    }
    vk::Buffer staging(device, {total, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, vk::MemoryUse::Upload});
    std::vector<VkBufferImageCopy> copies;
    for (uint32_t i = 0; i < mip_count; ++i) {
        const uint32_t w = std::max(width >> i, 1u), h = std::max(height >> i, 1u);
        std::memcpy(static_cast<uint8_t*>(staging.mapped()) + offsets[i], mips[i],
                    size_t(w) * h * bytes_per_texel);
        VkBufferImageCopy copy{};
        copy.bufferOffset = offsets[i];
        copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, i, 0, 1};
        copy.imageExtent = {w, h, 1};
        copies.push_back(copy);
    }
    commands.run([&](VkCommandBuffer cmd) {
        vk::ImageTransition t = toTransferDst(image);
        vk::transition(cmd, t);
        vkCmdCopyBufferToImage(cmd, staging.handle(), image.handle(),
                               VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                               static_cast<uint32_t>(copies.size()), copies.data());
        t.src_stage = VK_PIPELINE_STAGE_2_COPY_BIT;
        t.src_access = VK_ACCESS_2_TRANSFER_WRITE_BIT;
        t.old_layout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        t.dst_stage = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
        t.dst_access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT;
        t.new_layout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        vk::transition(cmd, t);
    });
    return image;
}

}  // namespace lantern::render
