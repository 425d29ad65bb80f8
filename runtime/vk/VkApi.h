// VkApi: the Vulkan entry points, loaded at run time from libvulkan.so.1.
// Contract: process-wide function pointers (like volk). loadVulkanLoader() opens
// the loader once; loadInstanceFunctions()/loadDeviceFunctions() fill the rest
// after the one instance/device of the process exists. Any thread may call the
// loaded functions; loading happens on the main thread before other threads start.
// The program never links libvulkan, so a thin peer starts on a machine that has
// no Vulkan loader at all: only host paths call loadVulkanLoader().
#pragma once

#include <vulkan/vulkan.h>

#include <string>

#include "core/Result.h"

#define LANTERN_VK_GLOBAL_FUNCTIONS(X)        \
    X(vkCreateInstance)                       \
    X(vkEnumerateInstanceExtensionProperties) \
    X(vkEnumerateInstanceLayerProperties)     \
    X(vkEnumerateInstanceVersion)

#define LANTERN_VK_INSTANCE_FUNCTIONS(X)         \
    X(vkDestroyInstance)                         \
    X(vkEnumeratePhysicalDevices)                \
    X(vkGetPhysicalDeviceProperties)             \
    X(vkGetPhysicalDeviceProperties2)            \
    X(vkGetPhysicalDeviceFeatures2)              \
    X(vkGetPhysicalDeviceMemoryProperties)       \
    X(vkGetPhysicalDeviceQueueFamilyProperties)  \
    X(vkGetPhysicalDeviceFormatProperties)       \
    X(vkEnumerateDeviceExtensionProperties)      \
    X(vkCreateDevice)                            \
    X(vkGetDeviceProcAddr)                       \
    X(vkCreateDebugUtilsMessengerEXT)            \
    X(vkDestroyDebugUtilsMessengerEXT)           \
    X(vkDestroySurfaceKHR)                       \
    X(vkGetPhysicalDeviceSurfaceSupportKHR)      \
    X(vkGetPhysicalDeviceSurfaceCapabilitiesKHR) \
    X(vkGetPhysicalDeviceSurfaceFormatsKHR)      \
    X(vkGetPhysicalDeviceSurfacePresentModesKHR)

#define LANTERN_VK_DEVICE_FUNCTIONS(X)            \
    X(vkDestroyDevice)                            \
    X(vkGetDeviceQueue)                           \
    X(vkDeviceWaitIdle)                           \
    X(vkQueueSubmit2)                             \
    X(vkQueueWaitIdle)                            \
    X(vkCreateBuffer)                             \
    X(vkDestroyBuffer)                            \
    X(vkGetBufferMemoryRequirements)              \
    X(vkAllocateMemory)                           \
    X(vkFreeMemory)                               \
    X(vkBindBufferMemory)                         \
    X(vkMapMemory)                                \
    X(vkUnmapMemory)                              \
    X(vkFlushMappedMemoryRanges)                  \
    X(vkInvalidateMappedMemoryRanges)             \
    X(vkCreateImage)                              \
    X(vkDestroyImage)                             \
    X(vkGetImageMemoryRequirements)               \
    X(vkBindImageMemory)                          \
    X(vkCreateImageView)                          \
    X(vkDestroyImageView)                         \
    X(vkCreateSampler)                            \
    X(vkDestroySampler)                           \
    X(vkCreateShaderModule)                       \
    X(vkDestroyShaderModule)                      \
    X(vkCreatePipelineLayout)                     \
    X(vkDestroyPipelineLayout)                    \
    X(vkCreateGraphicsPipelines)                  \
    X(vkCreatePipelineCache)                      \
    X(vkDestroyPipelineCache)                     \
    X(vkGetPipelineCacheData)                     \
    X(vkCreateComputePipelines)                   \
    X(vkDestroyPipeline)                          \
    X(vkCreateDescriptorSetLayout)                \
    X(vkDestroyDescriptorSetLayout)               \
    X(vkCreateDescriptorPool)                     \
    X(vkDestroyDescriptorPool)                    \
    X(vkAllocateDescriptorSets)                   \
    X(vkUpdateDescriptorSets)                     \
    X(vkCreateCommandPool)                        \
    X(vkDestroyCommandPool)                       \
    X(vkAllocateCommandBuffers)                   \
    X(vkResetCommandPool)                         \
    X(vkBeginCommandBuffer)                       \
    X(vkEndCommandBuffer)                         \
    X(vkCreateFence)                              \
    X(vkDestroyFence)                             \
    X(vkWaitForFences)                            \
    X(vkResetFences)                              \
    X(vkGetFenceStatus)                           \
    X(vkCreateQueryPool)                          \
    X(vkDestroyQueryPool)                         \
    X(vkGetQueryPoolResults)                      \
    X(vkCmdResetQueryPool)                        \
    X(vkCmdWriteTimestamp2)                       \
    X(vkCmdPipelineBarrier2)                      \
    X(vkCmdBeginRendering)                        \
    X(vkCmdEndRendering)                          \
    X(vkCmdBindPipeline)                          \
    X(vkCmdBindDescriptorSets)                    \
    X(vkCmdBindVertexBuffers)                     \
    X(vkCmdBindIndexBuffer)                       \
    X(vkCmdPushConstants)                         \
    X(vkCmdDrawIndexed)                           \
    X(vkCmdDraw)                                  \
    X(vkCmdSetViewport)                           \
    X(vkCmdSetScissor)                            \
    X(vkCmdSetCullMode)                           \
    X(vkCmdSetDepthBias)                          \
    X(vkCmdCopyBuffer)                            \
    X(vkCmdCopyBufferToImage)                     \
    X(vkCmdCopyImageToBuffer)                     \
    X(vkCmdBlitImage)                             \
    X(vkCmdCopyImage)                             \
    X(vkCmdDispatch)                              \
    X(vkCmdClearColorImage)                       \
    X(vkCreateSemaphore)                          \
    X(vkDestroySemaphore)                         \
    X(vkCreateSwapchainKHR)                       \
    X(vkDestroySwapchainKHR)                      \
    X(vkGetSwapchainImagesKHR)                    \
    X(vkAcquireNextImageKHR)                      \
    X(vkQueuePresentKHR)                          \
    X(vkGetBufferDeviceAddress)                   \
    X(vkCreateAccelerationStructureKHR)           \
    X(vkDestroyAccelerationStructureKHR)          \
    X(vkGetAccelerationStructureBuildSizesKHR)    \
    X(vkCmdBuildAccelerationStructuresKHR)        \
    X(vkGetAccelerationStructureDeviceAddressKHR) \
    X(vkCreateRayTracingPipelinesKHR)             \
    X(vkGetRayTracingShaderGroupHandlesKHR)       \
    X(vkCmdTraceRaysKHR)

#define LANTERN_VK_DECLARE(name) extern PFN_##name name;
extern PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr;
LANTERN_VK_GLOBAL_FUNCTIONS(LANTERN_VK_DECLARE)
LANTERN_VK_INSTANCE_FUNCTIONS(LANTERN_VK_DECLARE)
LANTERN_VK_DEVICE_FUNCTIONS(LANTERN_VK_DECLARE)
#undef LANTERN_VK_DECLARE

namespace lantern::vk {

// Entries of extensions the device was created without stay null (the ray tracing ones
// when no tier needs them); callers check Device::rayPath() first.
// Opens the loader: $LANTERN_VULKAN_LOADER if set (tests point it at a missing
// file), else libvulkan.so.1. The error says what was tried and why it failed.
Result<void> loadVulkanLoader();
void loadInstanceFunctions(VkInstance instance);
void loadDeviceFunctions(VkDevice device);

}  // namespace lantern::vk
