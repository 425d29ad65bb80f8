#include "vk/Commands.h"

#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::vk {

ImmediateCommands::ImmediateCommands(const Device& device) : m_device(device) {
    VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pool.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pool.queueFamilyIndex = device.queueFamily();
    VK_CHECK(vkCreateCommandPool(device.handle(), &pool, nullptr, &m_pool));
    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = m_pool;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    VK_CHECK(vkAllocateCommandBuffers(device.handle(), &alloc, &m_cmd));
    VkFenceCreateInfo fence{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    VK_CHECK(vkCreateFence(device.handle(), &fence, nullptr, &m_fence));
}

ImmediateCommands::~ImmediateCommands() {
    vkDestroyFence(m_device.handle(), m_fence, nullptr);
    vkDestroyCommandPool(m_device.handle(), m_pool, nullptr);
}

void ImmediateCommands::run(const std::function<void(VkCommandBuffer)>& record) {
    VK_CHECK(vkResetCommandPool(m_device.handle(), m_pool, 0));
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    VK_CHECK(vkBeginCommandBuffer(m_cmd, &begin));
    record(m_cmd);
    VK_CHECK(vkEndCommandBuffer(m_cmd));
    VkCommandBufferSubmitInfo cmd_info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_SUBMIT_INFO};
    cmd_info.commandBuffer = m_cmd;
    VkSubmitInfo2 submit{VK_STRUCTURE_TYPE_SUBMIT_INFO_2};
    submit.commandBufferInfoCount = 1;
    submit.pCommandBufferInfos = &cmd_info;
    VK_CHECK(vkQueueSubmit2(m_device.queue(), 1, &submit, m_fence));
    VK_CHECK(vkWaitForFences(m_device.handle(), 1, &m_fence, VK_TRUE, UINT64_MAX));
    VK_CHECK(vkResetFences(m_device.handle(), 1, &m_fence));
}

VkShaderModule createShaderModule(VkDevice device, const uint32_t* code, size_t size_bytes) {
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = size_bytes;
    info.pCode = code;
    VkShaderModule module = VK_NULL_HANDLE;
    VK_CHECK(vkCreateShaderModule(device, &info, nullptr, &module));
    return module;
}

}  // namespace lantern::vk
