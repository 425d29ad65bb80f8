#include "vk/Swapchain.h"

#include <algorithm>

#include "vk/Device.h"
#include "vk/VkCheck.h"

namespace lantern::vk {

namespace {

VkSurfaceFormatKHR chooseFormat(VkPhysicalDevice gpu, VkSurfaceKHR surface) {
    uint32_t count = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(gpu, surface, &count, nullptr));
    std::vector<VkSurfaceFormatKHR> formats(count);
    VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(gpu, surface, &count, formats.data()));
    for (const auto& f : formats) {
        if (f.format == VK_FORMAT_B8G8R8A8_UNORM || f.format == VK_FORMAT_R8G8B8A8_UNORM) return f;
    }
    return formats.at(0);
}

VkPresentModeKHR chooseMode(VkPhysicalDevice gpu, VkSurfaceKHR surface, bool vsync) {
    if (vsync) return VK_PRESENT_MODE_FIFO_KHR;  // always available
    uint32_t count = 0;
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(gpu, surface, &count, nullptr));
    std::vector<VkPresentModeKHR> modes(count);
    VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(gpu, surface, &count, modes.data()));
    for (VkPresentModeKHR m : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR}) {
        if (std::find(modes.begin(), modes.end(), m) != modes.end()) return m;
    }
    return VK_PRESENT_MODE_FIFO_KHR;
}

}  // namespace

VkSemaphore createSemaphore(VkDevice device) {
    VkSemaphoreCreateInfo info{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore semaphore = VK_NULL_HANDLE;
    VK_CHECK(vkCreateSemaphore(device, &info, nullptr, &semaphore));
    return semaphore;
}

Swapchain::Swapchain(const Device& device, const SwapchainDesc& desc)
    : m_device(device), m_desc(desc) {
    recreate(desc.width, desc.height);
}

Swapchain::~Swapchain() {
    vkDeviceWaitIdle(m_device.handle());
    destroy();
}

void Swapchain::destroy() {
    for (VkSemaphore s : m_render_done) vkDestroySemaphore(m_device.handle(), s, nullptr);
    m_render_done.clear();
    m_images.clear();
    if (m_swapchain != VK_NULL_HANDLE)
        vkDestroySwapchainKHR(m_device.handle(), m_swapchain, nullptr);
    m_swapchain = VK_NULL_HANDLE;
}

void Swapchain::recreate(uint32_t width, uint32_t height) {
    // Frames in flight may still present from the old chain: let them finish.
    vkDeviceWaitIdle(m_device.handle());
    destroy();
    VkSurfaceCapabilitiesKHR caps{};
    VK_CHECK(
        vkGetPhysicalDeviceSurfaceCapabilitiesKHR(m_device.physical(), m_device.surface(), &caps));
    if (caps.currentExtent.width != UINT32_MAX) {
        width = caps.currentExtent.width;
        height = caps.currentExtent.height;
    }
    width = std::clamp(width, caps.minImageExtent.width, caps.maxImageExtent.width);
    height = std::clamp(height, caps.minImageExtent.height, caps.maxImageExtent.height);
    m_extent = {width, height};
    if (width == 0 || height == 0) return;  // minimised
    const VkSurfaceFormatKHR format = chooseFormat(m_device.physical(), m_device.surface());
    m_format = format.format;
    VkSwapchainCreateInfoKHR info{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
    info.surface = m_device.surface();
    info.minImageCount = std::max(caps.minImageCount, 2u);
    if (caps.maxImageCount > 0)
        info.minImageCount = std::min(info.minImageCount + 1, caps.maxImageCount);
    info.imageFormat = format.format;
    info.imageColorSpace = format.colorSpace;
    info.imageExtent = m_extent;
    info.imageArrayLayers = 1;
    info.imageUsage = VK_IMAGE_USAGE_TRANSFER_DST_BIT;
    info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
    info.preTransform = caps.currentTransform;
    info.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    info.presentMode = chooseMode(m_device.physical(), m_device.surface(), m_desc.vsync);
    info.clipped = VK_TRUE;
    VK_CHECK(vkCreateSwapchainKHR(m_device.handle(), &info, nullptr, &m_swapchain));
    uint32_t count = 0;
    VK_CHECK(vkGetSwapchainImagesKHR(m_device.handle(), m_swapchain, &count, nullptr));
    m_images.resize(count);
    VK_CHECK(vkGetSwapchainImagesKHR(m_device.handle(), m_swapchain, &count, m_images.data()));
    for (uint32_t i = 0; i < count; ++i)
        m_render_done.push_back(createSemaphore(m_device.handle()));
}

AcquireResult Swapchain::acquire(VkSemaphore signal, uint32_t* index) {
    if (!usable()) return AcquireResult::Minimised;
    const VkResult r = vkAcquireNextImageKHR(m_device.handle(), m_swapchain, UINT64_MAX, signal,
                                             VK_NULL_HANDLE, index);
    if (r == VK_ERROR_OUT_OF_DATE_KHR) return AcquireResult::OutOfDate;
    if (r != VK_SUBOPTIMAL_KHR) VK_CHECK(r);  // SUBOPTIMAL still acquired: present it
    return AcquireResult::Ready;
}

bool Swapchain::present(uint32_t index, VkSemaphore wait) {
    VkPresentInfoKHR info{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
    info.waitSemaphoreCount = 1;
    info.pWaitSemaphores = &wait;
    info.swapchainCount = 1;
    info.pSwapchains = &m_swapchain;
    info.pImageIndices = &index;
    const VkResult r = vkQueuePresentKHR(m_device.queue(), &info);
    if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) return false;
    VK_CHECK(r);
    return true;
}

}  // namespace lantern::vk
