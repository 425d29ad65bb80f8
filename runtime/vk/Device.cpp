#include "vk/Device.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "vk/VkCheck.h"

namespace lantern::vk {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

bool hasLayer(const char* name) {
    uint32_t count = 0;
    vkEnumerateInstanceLayerProperties(&count, nullptr);
    std::vector<VkLayerProperties> layers(count);
    vkEnumerateInstanceLayerProperties(&count, layers.data());
    return std::any_of(layers.begin(), layers.end(), [&](const VkLayerProperties& l) {
        return std::strcmp(l.layerName, name) == 0;
    });
}

int typeRank(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
            return 4;
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
            return 3;
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
            return 2;
        case VK_PHYSICAL_DEVICE_TYPE_CPU:
            return 1;
        default:
            return 0;
    }
}

// The features a run hides: DeviceDesc's, LANTERN_HIDE_FEATURES's and --rt-path's.
Result<HiddenFeatures> hiddenFeatures(const DeviceDesc& desc) {
    HiddenFeatures h = desc.hidden;
    if (const char* env = std::getenv("LANTERN_HIDE_FEATURES"); env != nullptr) {
        auto parsed = parseHiddenFeatures(env);
        if (!parsed) return makeError("LANTERN_HIDE_FEATURES: " + parsed.error());
        h.acceleration_structure |= parsed->acceleration_structure;
        h.ray_query |= parsed->ray_query;
        h.ray_tracing_pipeline |= parsed->ray_tracing_pipeline;
    }
    if (desc.rt_path == RayPathRequest::Query) h.ray_tracing_pipeline = true;
    if (desc.rt_path == RayPathRequest::Pipeline) h.ray_query = true;
    return h;
}

}  // namespace

const char* rayPathName(RayPath path) {
    switch (path) {
        case RayPath::None:
            return "none";
        case RayPath::Query:
            return "ray-query";
        case RayPath::Pipeline:
            return "rt-pipeline";
    }
    return "none";
}

Result<RayPathRequest> parseRayPathRequest(std::string_view text) {
    if (text == "auto") return RayPathRequest::Auto;
    if (text == "query") return RayPathRequest::Query;
    if (text == "pipeline") return RayPathRequest::Pipeline;
    return makeError("--rt-path '" + std::string(text) + "': expected auto, query or pipeline");
}

bool validationRequestedByEnvironment() {
#ifndef NDEBUG
    return true;
#else
    const char* env = std::getenv("LANTERN_VALIDATION");
    return env != nullptr && env[0] != '\0' && std::strcmp(env, "0") != 0;
#endif
}

// DeviceDesc::cpu_driver_priority, or LANTERN_CPU_DRIVER_PRIORITY when set.
static Result<int> cpuDriverPriorityOf(const DeviceDesc& desc) {
    const char* env = std::getenv("LANTERN_CPU_DRIVER_PRIORITY");
    if (env == nullptr || *env == '\0')
        return std::clamp(desc.cpu_driver_priority, 0, kCpuDriverIdle);
    if (std::strcmp(env, "idle") == 0) return kCpuDriverIdle;
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (*end != '\0' || v < 0 || v > 19)
        return makeError(std::string("LANTERN_CPU_DRIVER_PRIORITY=") + env +
                         ": not \"idle\" (SCHED_IDLE) or a nice value from 0 (leave the render "
                         "threads) to 19");
    return int(v);
}

Result<std::unique_ptr<Device>> Device::create(const DeviceDesc& desc) {
    if (auto loaded = loadVulkanLoader(); !loaded) return makeError(loaded.error());
    std::unique_ptr<Device> device(new Device());
    device->m_quiet = desc.quiet;
    device->m_simulated_allocation_limit = desc.simulated_allocation_limit;
    device->m_ray_tracing = desc.ray_tracing;
    auto priority = cpuDriverPriorityOf(desc);
    if (!priority) return makeError(priority.error());
    device->m_cpu_driver_priority = *priority;
    auto hidden = hiddenFeatures(desc);
    if (!hidden) return makeError(hidden.error());
    const bool validation = desc.validation || validationRequestedByEnvironment();
    if (auto r = device->createInstance(validation, desc.instance_extensions); !r) {
        return makeError(r.error());
    }
    if (desc.create_surface) {
        device->m_surface = desc.create_surface(device->m_instance);
        if (device->m_surface == VK_NULL_HANDLE) {
            return makeError("the window system could not make a Vulkan surface");
        }
    }
    if (auto r = device->chooseDevice(desc.device_index, *hidden); !r) return makeError(r.error());
    if (auto r = device->createLogicalDevice(); !r) return makeError(r.error());
    return device;
}

Result<void> Device::createInstance(bool validation, const std::vector<std::string>& wanted) {
    if (vkEnumerateInstanceVersion) vkEnumerateInstanceVersion(&m_instance_info.loader_version);
    if (m_instance_info.loader_version < VK_API_VERSION_1_3) {
        return makeError("the Vulkan loader is version " +
                         versionString(m_instance_info.loader_version) + "; Lantern needs 1.3");
    }
    if (validation && !hasLayer(kValidationLayer)) {
        return makeError(std::string("validation was asked for but ") + kValidationLayer +
                         " is not installed (Debian: vulkan-validationlayers)");
    }
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    app.pApplicationName = "lantern";
    app.pEngineName = "lantern";
    app.apiVersion = VK_API_VERSION_1_3;
    std::vector<const char*> layers;
    std::vector<const char*> extensions;
    for (const auto& e : wanted) extensions.push_back(e.c_str());
    if (validation) {
        layers.push_back(kValidationLayer);
        extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    }
    VkInstanceCreateInfo info{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    info.pApplicationInfo = &app;
    info.enabledLayerCount = static_cast<uint32_t>(layers.size());
    info.ppEnabledLayerNames = layers.data();
    info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    VkResult result = vkCreateInstance(&info, nullptr, &m_instance);
    if (result == VK_ERROR_INCOMPATIBLE_DRIVER) {
        return makeError(
            "no Vulkan driver is installed (vkCreateInstance: VK_ERROR_INCOMPATIBLE_DRIVER)");
    }
    if (result != VK_SUCCESS) {
        return makeError(std::string("vkCreateInstance failed: ") + resultName(result));
    }
    loadInstanceFunctions(m_instance);
    m_instance_info.validation = validation;
    if (validation) {
        VkDebugUtilsMessengerCreateInfoEXT messenger{
            VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
        messenger.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                    VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
        messenger.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                                VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
        messenger.pfnUserCallback = &Device::onValidationMessage;
        messenger.pUserData = this;
        VK_CHECK(vkCreateDebugUtilsMessengerEXT(m_instance, &messenger, nullptr, &m_messenger));
    }
    return {};
}

Result<void> Device::chooseDevice(int index, const HiddenFeatures& hidden) {
    uint32_t count = 0;
    VK_CHECK(vkEnumeratePhysicalDevices(m_instance, &count, nullptr));
    std::vector<VkPhysicalDevice> handles(count);
    VK_CHECK(vkEnumeratePhysicalDevices(m_instance, &count, handles.data()));
    if (count == 0) return makeError("no Vulkan device found (the loader lists none)");
    for (uint32_t i = 0; i < count; ++i) {
        m_instance_info.devices.push_back(queryPhysicalDevice(handles[i], i));
        hideFeatures(m_instance_info.devices.back(), hidden);
    }
    const auto& devices = m_instance_info.devices;
    if (index >= 0) {
        if (static_cast<uint32_t>(index) >= count) {
            return makeError("--device " + std::to_string(index) + ": only " +
                             std::to_string(count) + " Vulkan device(s) here");
        }
        const auto& chosen = devices[static_cast<size_t>(index)];
        if (std::string why = chosen.rasterBlocker(); !why.empty()) {
            return makeError("--device " + std::to_string(index) + " (" + chosen.name +
                             ") cannot render: " + why);
        }
        m_info = chosen;
        return {};
    }
    const PhysicalDeviceInfo* best = nullptr;
    std::string reasons;
    for (const auto& d : devices) {
        if (std::string why = d.rasterBlocker(); !why.empty()) {
            reasons += "\n  " + d.name + ": " + why;
            continue;
        }
        if (best == nullptr || typeRank(d.type) > typeRank(best->type)) best = &d;
    }
    if (best == nullptr) return makeError("no Vulkan device can render Lantern:" + reasons);
    m_info = *best;
    return {};
}

Result<void> Device::createLogicalDevice() {
    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    v13.dynamicRendering = VK_TRUE;
    v13.synchronization2 = VK_TRUE;
    v13.maintenance4 = m_info.maintenance4;
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES,
                                         &v13};
    v12.runtimeDescriptorArray = VK_TRUE;
    v12.descriptorBindingPartiallyBound = VK_TRUE;
    v12.descriptorBindingVariableDescriptorCount = VK_TRUE;
    v12.shaderSampledImageArrayNonUniformIndexing = VK_TRUE;
    v12.hostQueryReset = m_info.host_query_reset;
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &v12};
    features.features.samplerAnisotropy = m_info.sampler_anisotropy;
    std::vector<const char*> extensions;
    // Ray tracing only when a tier may need it, and one path only: the other one's
    // extension stays off, so a path never leans on a feature it does not ask for.
    VkPhysicalDeviceAccelerationStructureFeaturesKHR accel{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR};
    VkPhysicalDeviceRayQueryFeaturesKHR ray_query{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR};
    VkPhysicalDeviceRayTracingPipelineFeaturesKHR rt_pipeline{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
    const bool wanted =
        m_ray_tracing == RayTracing::On ||
        (m_ray_tracing == RayTracing::OnGpu && m_info.type != VK_PHYSICAL_DEVICE_TYPE_CPU);
    const bool rt_base = wanted && m_info.acceleration_structure && m_info.buffer_device_address &&
                         m_info.hasExtension(VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME);
    if (rt_base && (m_info.ray_query || m_info.ray_tracing_pipeline)) {
        m_ray_path = m_info.ray_query ? RayPath::Query : RayPath::Pipeline;
        v12.bufferDeviceAddress = VK_TRUE;
        accel.accelerationStructure = VK_TRUE;
        v13.pNext = &accel;
        extensions.push_back(VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME);
        extensions.push_back(VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME);
        if (m_ray_path == RayPath::Query) {
            ray_query.rayQuery = VK_TRUE;
            accel.pNext = &ray_query;
            extensions.push_back(VK_KHR_RAY_QUERY_EXTENSION_NAME);
        } else {
            rt_pipeline.rayTracingPipeline = VK_TRUE;
            accel.pNext = &rt_pipeline;
            extensions.push_back(VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME);
        }
    }

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    queue.queueFamilyIndex = m_info.queue_family;
    queue.queueCount = 1;
    queue.pQueuePriorities = &priority;
    if (m_surface != VK_NULL_HANDLE) {
        VkBool32 present = VK_FALSE;
        vkGetPhysicalDeviceSurfaceSupportKHR(m_info.handle, m_info.queue_family, m_surface,
                                             &present);
        if (present != VK_TRUE) {
            return makeError(m_info.name +
                             " cannot present to this window from its graphics queue");
        }
        extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
    }
    VkDeviceCreateInfo info{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
    info.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    info.ppEnabledExtensionNames = extensions.data();
    info.queueCreateInfoCount = 1;
    info.pQueueCreateInfos = &queue;
    VkResult result = vkCreateDevice(m_info.handle, &info, nullptr, &m_device);
    if (result != VK_SUCCESS) {
        return makeError("vkCreateDevice on " + m_info.name + " failed: " + resultName(result));
    }
    loadDeviceFunctions(m_device);
    vkGetDeviceQueue(m_device, m_info.queue_family, 0, &m_queue);
    vkGetPhysicalDeviceMemoryProperties(m_info.handle, &m_memory);
    if (!m_quiet) {
        std::fprintf(stderr, "lantern: device %u: %s (%s, %s %s)%s%s%s\n", m_info.index,
                     m_info.name.c_str(), deviceTypeName(m_info.type), m_info.driver_name.c_str(),
                     m_info.driver_info.c_str(), validationEnabled() ? ", validation on" : "",
                     m_ray_path != RayPath::None ? ", rays by " : "",
                     m_ray_path != RayPath::None ? rayPathName(m_ray_path) : "");
    }
    return {};
}

const CpuDriverThreads& Device::yieldCpuRendering() {
    if (m_cpu_yielded || m_info.type != VK_PHYSICAL_DEVICE_TYPE_CPU) return m_cpu_threads;
    m_cpu_yielded = true;
    // lavapipe started its rasterizer threads with the device.
    m_cpu_threads = lowerCpuDriverThreads(m_cpu_driver_priority);
    if (!m_quiet && m_cpu_threads.found > 0)
        std::fprintf(stderr, "lantern: device %u: %zu of %zu render threads at %s%s%s\n",
                     m_info.index, m_cpu_threads.lowered, m_cpu_threads.found,
                     cpuDriverPriorityName(m_cpu_driver_priority).c_str(),
                     m_cpu_threads.error.empty() ? "" : "; ", m_cpu_threads.error.c_str());
    return m_cpu_threads;
}

Device::~Device() {
    if (m_device != VK_NULL_HANDLE) {
        vkDeviceWaitIdle(m_device);
        vkDestroyDevice(m_device, nullptr);
    }
    if (m_surface != VK_NULL_HANDLE) vkDestroySurfaceKHR(m_instance, m_surface, nullptr);
    if (m_messenger != VK_NULL_HANDLE)
        vkDestroyDebugUtilsMessengerEXT(m_instance, m_messenger, nullptr);
    if (m_instance != VK_NULL_HANDLE) vkDestroyInstance(m_instance, nullptr);
}

uint32_t Device::findMemoryType(uint32_t type_bits, VkMemoryPropertyFlags required,
                                VkMemoryPropertyFlags preferred) const {
    uint32_t fallback = UINT32_MAX;
    for (uint32_t i = 0; i < m_memory.memoryTypeCount; ++i) {
        if ((type_bits & (1u << i)) == 0) continue;
        const VkMemoryPropertyFlags flags = m_memory.memoryTypes[i].propertyFlags;
        if ((flags & required) != required) continue;
        if ((flags & preferred) == preferred) return i;
        if (fallback == UINT32_MAX) fallback = i;
    }
    return fallback;
}

std::vector<std::string> Device::validationMessages() const {
    std::lock_guard lock(m_messages_mutex);
    return m_messages;
}

void Device::resetValidationCounters() {
    std::lock_guard lock(m_messages_mutex);
    m_messages.clear();
    m_validation_errors = 0;
    m_validation_any = 0;
}

VKAPI_ATTR VkBool32 VKAPI_CALL Device::onValidationMessage(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
    auto* self = static_cast<Device*>(user);
    const bool error = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) != 0;
    std::string text = std::string(error ? "validation error: " : "validation warning: ") +
                       (data->pMessageIdName ? data->pMessageIdName : "") + " " +
                       (data->pMessage ? data->pMessage : "");
    std::fprintf(stderr, "lantern: %s\n", text.c_str());
    self->m_validation_any.fetch_add(1);
    if (error) {
        self->m_validation_errors.fetch_add(1);
        std::lock_guard lock(self->m_messages_mutex);
        if (self->m_messages.size() < 64) self->m_messages.push_back(std::move(text));
    }
    return VK_FALSE;
}

}  // namespace lantern::vk
