// ImmediateCommands: record-submit-wait for work done at load time (uploads, mip
// generation). Contract: render thread only; never used inside a frame, since it
// waits for the GPU. Staging buffers live until the wait returns.
#pragma once

#include <functional>

#include "vk/VkApi.h"

namespace lantern::vk {

class Device;

class ImmediateCommands {
public:
    explicit ImmediateCommands(const Device& device);
    ~ImmediateCommands();
    ImmediateCommands(const ImmediateCommands&) = delete;
    ImmediateCommands& operator=(const ImmediateCommands&) = delete;

    // Records through `record`, submits, and waits for the GPU to finish it.
    void run(const std::function<void(VkCommandBuffer)>& record);

private:
    const Device& m_device;
    VkCommandPool m_pool = VK_NULL_HANDLE;
    VkCommandBuffer m_cmd = VK_NULL_HANDLE;
    VkFence m_fence = VK_NULL_HANDLE;
};

VkShaderModule createShaderModule(VkDevice device, const uint32_t* code, size_t size_bytes);

}  // namespace lantern::vk
