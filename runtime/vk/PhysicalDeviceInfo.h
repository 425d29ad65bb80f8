// PhysicalDeviceInfo: what one VkPhysicalDevice is and can do, read once.
// Contract: plain data filled by queryPhysicalDevice() on the main thread; used to
// choose a device, to enable features, and by `lantern caps`. Features alone never
// pick a rendering tier (DESIGN §7): this only says what is possible.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/Result.h"

namespace lantern::vk {

struct MemoryHeapInfo {
    uint64_t size = 0;
    bool device_local = false;
};

struct PhysicalDeviceInfo {
    VkPhysicalDevice handle = VK_NULL_HANDLE;
    uint32_t index = 0;
    std::string name;
    VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
    uint32_t vendor_id = 0;
    uint32_t device_id = 0;
    uint32_t api_version = 0;
    uint32_t driver_version = 0;
    std::string driver_name;
    std::string driver_info;
    std::array<uint8_t, VK_UUID_SIZE> pipeline_cache_uuid{};  // a pipeline cache's identity
    std::vector<MemoryHeapInfo> heaps;
    uint32_t max_image_dimension_2d = 0;
    // The largest storage buffer one descriptor may see (lavapipe: 128 MiB): bounds the
    // ReSTIR passes' reservoir regions, one buffer each.
    uint64_t max_storage_buffer_range = 0;
    float timestamp_period_ns = 0.0f;
    bool timestamp_compute_and_graphics = false;
    uint32_t queue_family = UINT32_MAX;  // graphics + compute + transfer
    uint32_t timestamp_valid_bits = 0;

    bool dynamic_rendering = false;
    bool synchronization2 = false;
    bool maintenance4 = false;
    bool buffer_device_address = false;
    bool descriptor_indexing = false;  // the bits the renderer needs, all of them
    bool host_query_reset = false;
    bool sampler_anisotropy = false;
    bool acceleration_structure = false;
    bool ray_query = false;
    bool ray_tracing_pipeline = false;
    bool invocation_reorder = false;
    // Ray tracing limits (0 without the extensions): shader binding table records and the
    // alignment of an acceleration structure build's scratch memory.
    uint32_t sbt_handle_size = 0;
    uint32_t sbt_handle_alignment = 0;
    uint32_t sbt_base_alignment = 0;
    uint32_t as_scratch_alignment = 0;
    std::vector<std::string> extensions;

    bool hasExtension(const char* name) const;
    // Empty when the device can run the raster tier, else why not.
    std::string rasterBlocker() const;
};

PhysicalDeviceInfo queryPhysicalDevice(VkPhysicalDevice device, uint32_t index);

// Features to treat as absent: a device (or a test) that must run without them even
// though the driver has them. `lantern --rt-path` and LANTERN_HIDE_FEATURES set these.
struct HiddenFeatures {
    bool acceleration_structure = false;
    bool ray_query = false;
    bool ray_tracing_pipeline = false;
    bool any() const { return acceleration_structure || ray_query || ray_tracing_pipeline; }
};
void hideFeatures(PhysicalDeviceInfo& info, const HiddenFeatures& hidden);
// "acceleration-structure,ray-query,rt-pipeline" (any subset, comma separated); an unknown
// name is an error naming it.
Result<HiddenFeatures> parseHiddenFeatures(std::string_view text);
const char* deviceTypeName(VkPhysicalDeviceType type);
std::string versionString(uint32_t api_version);
std::string driverVersionString(uint32_t vendor_id, uint32_t driver_version);

}  // namespace lantern::vk
