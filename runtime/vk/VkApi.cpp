#include "vk/VkApi.h"

#include <dlfcn.h>

#include <cstdlib>

#define LANTERN_VK_DEFINE(name) PFN_##name name = nullptr;
PFN_vkGetInstanceProcAddr vkGetInstanceProcAddr = nullptr;
LANTERN_VK_GLOBAL_FUNCTIONS(LANTERN_VK_DEFINE)
LANTERN_VK_INSTANCE_FUNCTIONS(LANTERN_VK_DEFINE)
LANTERN_VK_DEVICE_FUNCTIONS(LANTERN_VK_DEFINE)
#undef LANTERN_VK_DEFINE

namespace lantern::vk {

namespace {
void* g_loader = nullptr;
}

Result<void> loadVulkanLoader() {
    if (g_loader != nullptr) return {};
    const char* override_path = std::getenv("LANTERN_VULKAN_LOADER");
    const char* path = override_path != nullptr ? override_path : "libvulkan.so.1";
    g_loader = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (g_loader == nullptr) {
        const char* why = dlerror();
        return makeError(std::string("no Vulkan loader: cannot open ") + path + " (" +
                         (why ? why : "unknown reason") +
                         "); install libvulkan1 and a Vulkan driver to host, or join as a "
                         "thin peer, which needs no Vulkan");
    }
    vkGetInstanceProcAddr =
        reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(g_loader, "vkGetInstanceProcAddr"));
    if (vkGetInstanceProcAddr == nullptr) {
        return makeError(std::string(path) + " has no vkGetInstanceProcAddr: not a Vulkan loader");
    }
#define LANTERN_VK_LOAD(name) \
    name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(nullptr, #name));
    LANTERN_VK_GLOBAL_FUNCTIONS(LANTERN_VK_LOAD)
#undef LANTERN_VK_LOAD
    if (vkCreateInstance == nullptr) return makeError(std::string(path) + ": no vkCreateInstance");
    return {};
}

void loadInstanceFunctions(VkInstance instance) {
#define LANTERN_VK_LOAD(name) \
    name = reinterpret_cast<PFN_##name>(vkGetInstanceProcAddr(instance, #name));
    LANTERN_VK_INSTANCE_FUNCTIONS(LANTERN_VK_LOAD)
#undef LANTERN_VK_LOAD
}

void loadDeviceFunctions(VkDevice device) {
#define LANTERN_VK_LOAD(name) \
    name = reinterpret_cast<PFN_##name>(vkGetDeviceProcAddr(device, #name));
    LANTERN_VK_DEVICE_FUNCTIONS(LANTERN_VK_LOAD)
#undef LANTERN_VK_LOAD
}

}  // namespace lantern::vk
