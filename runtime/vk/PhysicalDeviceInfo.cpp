#include "vk/PhysicalDeviceInfo.h"

#include <algorithm>
#include <cstring>

#include "vk/VkApi.h"

namespace lantern::vk {

bool PhysicalDeviceInfo::hasExtension(const char* ext) const {
    return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

std::string PhysicalDeviceInfo::rasterBlocker() const {
    if (api_version < VK_API_VERSION_1_3) return "Vulkan " + versionString(api_version) + " < 1.3";
    if (!dynamic_rendering) return "no dynamicRendering";
    if (!synchronization2) return "no synchronization2";
    if (!descriptor_indexing) return "no descriptor indexing (partially bound sampled arrays)";
    if (queue_family == UINT32_MAX) return "no graphics+compute queue";
    return {};
}

namespace {

void readExtensions(PhysicalDeviceInfo& info) {
    uint32_t count = 0;
    vkEnumerateDeviceExtensionProperties(info.handle, nullptr, &count, nullptr);
    std::vector<VkExtensionProperties> props(count);
    vkEnumerateDeviceExtensionProperties(info.handle, nullptr, &count, props.data());
    for (const auto& p : props) info.extensions.emplace_back(p.extensionName);
    std::sort(info.extensions.begin(), info.extensions.end());
}

void readProperties(PhysicalDeviceInfo& info) {
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceRayTracingPipelinePropertiesKHR rt{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_PROPERTIES_KHR};
    VkPhysicalDeviceAccelerationStructurePropertiesKHR accel{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_PROPERTIES_KHR};
    void* chain = &driver;
    if (info.hasExtension(VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME)) {
        rt.pNext = chain;
        chain = &rt;
    }
    if (info.hasExtension(VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME)) {
        accel.pNext = chain;
        chain = &accel;
    }
    VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, chain};
    vkGetPhysicalDeviceProperties2(info.handle, &props);
    info.sbt_handle_size = rt.shaderGroupHandleSize;
    info.sbt_handle_alignment = rt.shaderGroupHandleAlignment;
    info.sbt_base_alignment = rt.shaderGroupBaseAlignment;
    info.as_scratch_alignment = accel.minAccelerationStructureScratchOffsetAlignment;
    const auto& p = props.properties;
    info.name = p.deviceName;
    info.type = p.deviceType;
    info.vendor_id = p.vendorID;
    info.device_id = p.deviceID;
    info.api_version = p.apiVersion;
    info.driver_version = p.driverVersion;
    info.driver_name = driver.driverName;
    info.driver_info = driver.driverInfo;
    std::copy(std::begin(p.pipelineCacheUUID), std::end(p.pipelineCacheUUID),
              info.pipeline_cache_uuid.begin());
    info.max_image_dimension_2d = p.limits.maxImageDimension2D;
    info.max_storage_buffer_range = p.limits.maxStorageBufferRange;
    info.timestamp_period_ns = p.limits.timestampPeriod;
    info.timestamp_compute_and_graphics = p.limits.timestampComputeAndGraphics == VK_TRUE;

    VkPhysicalDeviceMemoryProperties mem{};
    vkGetPhysicalDeviceMemoryProperties(info.handle, &mem);
    for (uint32_t i = 0; i < mem.memoryHeapCount; ++i) {
        info.heaps.push_back({mem.memoryHeaps[i].size,
                              (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT) != 0});
    }

    uint32_t family_count = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(info.handle, &family_count, nullptr);
    std::vector<VkQueueFamilyProperties> families(family_count);
    vkGetPhysicalDeviceQueueFamilyProperties(info.handle, &family_count, families.data());
    const VkQueueFlags needed = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    for (uint32_t i = 0; i < family_count; ++i) {
        if ((families[i].queueFlags & needed) == needed) {
            info.queue_family = i;
            info.timestamp_valid_bits = families[i].timestampValidBits;
            break;
        }
    }
}

void readFeatures(PhysicalDeviceInfo& info) {
    VkPhysicalDeviceRayQueryFeaturesKHR ray_query{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR};
    VkPhysicalDeviceRayTracingPipelineFeaturesKHR rt_pipeline{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR};
    VkPhysicalDeviceAccelerationStructureFeaturesKHR accel{
        VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR};
    VkPhysicalDeviceVulkan13Features v13{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES};
    VkPhysicalDeviceVulkan12Features v12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES,
                                         &v13};
    void* chain = &v12;
    // Only chain extension structs the device knows, or the driver may reject them.
    if (info.hasExtension(VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME)) {
        accel.pNext = chain;
        chain = &accel;
    }
    if (info.hasExtension(VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME)) {
        rt_pipeline.pNext = chain;
        chain = &rt_pipeline;
    }
    if (info.hasExtension(VK_KHR_RAY_QUERY_EXTENSION_NAME)) {
        ray_query.pNext = chain;
        chain = &ray_query;
    }
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, chain};
    if (info.api_version < VK_API_VERSION_1_3) v12.pNext = nullptr;  // 1.3 struct unknown
    vkGetPhysicalDeviceFeatures2(info.handle, &features);

    info.dynamic_rendering = v13.dynamicRendering;
    info.synchronization2 = v13.synchronization2;
    info.maintenance4 = v13.maintenance4;
    info.buffer_device_address = v12.bufferDeviceAddress;
    info.host_query_reset = v12.hostQueryReset;
    info.descriptor_indexing = v12.runtimeDescriptorArray && v12.descriptorBindingPartiallyBound &&
                               v12.descriptorBindingVariableDescriptorCount &&
                               v12.shaderSampledImageArrayNonUniformIndexing;
    info.sampler_anisotropy = features.features.samplerAnisotropy;
    info.acceleration_structure = accel.accelerationStructure;
    info.ray_tracing_pipeline = rt_pipeline.rayTracingPipeline;
    info.ray_query = ray_query.rayQuery;
    info.invocation_reorder = info.hasExtension("VK_NV_ray_tracing_invocation_reorder") ||
                              info.hasExtension("VK_EXT_ray_tracing_invocation_reorder");
}

}  // namespace

PhysicalDeviceInfo queryPhysicalDevice(VkPhysicalDevice device, uint32_t index) {
    PhysicalDeviceInfo info;
    info.handle = device;
    info.index = index;
    readExtensions(info);
    readProperties(info);
    readFeatures(info);
    return info;
}

void hideFeatures(PhysicalDeviceInfo& info, const HiddenFeatures& hidden) {
    if (hidden.acceleration_structure) info.acceleration_structure = false;
    if (hidden.ray_query) info.ray_query = false;
    if (hidden.ray_tracing_pipeline) info.ray_tracing_pipeline = false;
}

Result<HiddenFeatures> parseHiddenFeatures(std::string_view text) {
    HiddenFeatures h;
    while (!text.empty()) {
        const size_t comma = text.find(',');
        const std::string_view name = text.substr(0, comma);
        if (name == "acceleration-structure")
            h.acceleration_structure = true;
        else if (name == "ray-query")
            h.ray_query = true;
        else if (name == "rt-pipeline")
            h.ray_tracing_pipeline = true;
        else if (!name.empty())
            return makeError("hidden feature '" + std::string(name) +
                             "': expected acceleration-structure, ray-query or rt-pipeline");
        text = comma == std::string_view::npos ? std::string_view() : text.substr(comma + 1);
    }
    return h;
}

const char* deviceTypeName(VkPhysicalDeviceType type) {
    switch (type) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
            return "discrete";
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
            return "integrated";
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
            return "virtual";
        case VK_PHYSICAL_DEVICE_TYPE_CPU:
            return "cpu";
        default:
            return "other";
    }
}

std::string versionString(uint32_t v) {
    return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
           "." + std::to_string(VK_API_VERSION_PATCH(v));
}

std::string driverVersionString(uint32_t vendor_id, uint32_t v) {
    // NVIDIA packs 10.8.8.6 bits; everyone else here uses the Vulkan API packing.
    if (vendor_id == 0x10DE) {
        return std::to_string((v >> 22) & 0x3ff) + "." + std::to_string((v >> 14) & 0xff) + "." +
               std::to_string((v >> 6) & 0xff) + "." + std::to_string(v & 0x3f);
    }
    return versionString(v);
}

}  // namespace lantern::vk
