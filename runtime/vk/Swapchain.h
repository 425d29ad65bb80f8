// Swapchain: the window's presentable images. Contract: render thread only; owned by
// the windowed host loop; recreated (after a device wait) when the window resizes or
// the surface reports OUT_OF_DATE/SUBOPTIMAL; a zero-sized (minimised) window has no
// swapchain and the loop skips presenting until it has a size again.
// The format is a UNORM one when offered: views arrive already sRGB-encoded by the
// tonemap pass and are copied byte for byte.
#pragma once

#include <vector>

#include "vk/Owned.h"
#include "vk/VkApi.h"

namespace lantern::vk {

class Device;

struct SwapchainDesc {
    uint32_t width = 1280;
    uint32_t height = 720;
    bool vsync = true;  // FIFO; off: MAILBOX or IMMEDIATE when offered
};

enum class AcquireResult { Ready, OutOfDate, Minimised };

class Swapchain {
public:
    Swapchain(const Device& device, const SwapchainDesc& desc);
    ~Swapchain();
    Swapchain(const Swapchain&) = delete;
    Swapchain& operator=(const Swapchain&) = delete;

    // Waits for the device, then builds the chain for the new size (0 = minimised).
    void recreate(uint32_t width, uint32_t height);
    AcquireResult acquire(VkSemaphore signal, uint32_t* index);
    // False when the chain must be recreated (OUT_OF_DATE or SUBOPTIMAL).
    bool present(uint32_t index, VkSemaphore wait);

    bool usable() const { return m_swapchain != VK_NULL_HANDLE; }
    VkImage image(uint32_t index) const { return m_images[index]; }
    // Signalled by the frame that renders into image `index`; one per image, so a
    // semaphore is never reused before its present has consumed it.
    VkSemaphore renderDone(uint32_t index) const { return m_render_done[index]; }
    VkExtent2D extent() const { return m_extent; }
    VkFormat format() const { return m_format; }
    uint32_t imageCount() const { return static_cast<uint32_t>(m_images.size()); }

private:
    void destroy();
    const Device& m_device;
    SwapchainDesc m_desc;
    VkSwapchainKHR m_swapchain = VK_NULL_HANDLE;
    std::vector<VkImage> m_images;
    std::vector<VkSemaphore> m_render_done;
    VkExtent2D m_extent{0, 0};
    VkFormat m_format = VK_FORMAT_UNDEFINED;
};

VkSemaphore createSemaphore(VkDevice device);

}  // namespace lantern::vk
