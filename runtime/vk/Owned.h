// Owned<Handle>: move-only owner of one device-level Vulkan handle that needs no
// memory of its own (pipelines, layouts, pools, fences). Contract: destroyed on the
// render thread, after the GPU is done with it (see RetireList for resources that
// frames in flight may still use).
#pragma once

#include <utility>

#include "vk/VkApi.h"

namespace lantern::vk {

template <typename Handle>
struct Destroyer;

#define LANTERN_VK_DESTROYER(Type, fn)                                 \
    template <>                                                        \
    struct Destroyer<Type> {                                           \
        static void destroy(VkDevice d, Type h) { fn(d, h, nullptr); } \
    };
LANTERN_VK_DESTROYER(VkPipeline, vkDestroyPipeline)
LANTERN_VK_DESTROYER(VkPipelineLayout, vkDestroyPipelineLayout)
LANTERN_VK_DESTROYER(VkDescriptorSetLayout, vkDestroyDescriptorSetLayout)
LANTERN_VK_DESTROYER(VkDescriptorPool, vkDestroyDescriptorPool)
LANTERN_VK_DESTROYER(VkCommandPool, vkDestroyCommandPool)
LANTERN_VK_DESTROYER(VkFence, vkDestroyFence)
LANTERN_VK_DESTROYER(VkQueryPool, vkDestroyQueryPool)
LANTERN_VK_DESTROYER(VkShaderModule, vkDestroyShaderModule)
LANTERN_VK_DESTROYER(VkPipelineCache, vkDestroyPipelineCache)
#undef LANTERN_VK_DESTROYER

template <typename Handle>
class Owned {
public:
    Owned() = default;
    Owned(VkDevice device, Handle handle) : m_device(device), m_handle(handle) {}
    ~Owned() { reset(); }
    Owned(Owned&& o) noexcept
        : m_device(o.m_device), m_handle(std::exchange(o.m_handle, VK_NULL_HANDLE)) {}
    Owned& operator=(Owned&& o) noexcept {
        if (this != &o) {
            reset();
            m_device = o.m_device;
            m_handle = std::exchange(o.m_handle, VK_NULL_HANDLE);
        }
        return *this;
    }
    Owned(const Owned&) = delete;
    Owned& operator=(const Owned&) = delete;

    Handle get() const { return m_handle; }
    void reset() {
        if (m_handle != VK_NULL_HANDLE) Destroyer<Handle>::destroy(m_device, m_handle);
        m_handle = VK_NULL_HANDLE;
    }

private:
    VkDevice m_device = VK_NULL_HANDLE;
    Handle m_handle = VK_NULL_HANDLE;
};

}  // namespace lantern::vk
