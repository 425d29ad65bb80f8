// Device: the process's one Vulkan instance, chosen physical device, logical device
// and queue. Contract: created and destroyed on the main thread; move-only owner of
// everything it creates; queue submission happens only from the render thread.
// Validation (VK_LAYER_KHRONOS_validation) is on in debug builds, when
// LANTERN_VALIDATION=1 is set (ctest sets it) or DeviceDesc::validation asks; every
// error message it reports is counted, so a test can fail on it.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "core/Result.h"
#include "vk/CpuDriverThreads.h"
#include "vk/PhysicalDeviceInfo.h"
#include "vk/VkApi.h"

namespace lantern::vk {

// How a ray-traced tier traces its rays on this device (what the device was created with).
enum class RayPath : uint8_t { None, Query, Pipeline };
const char* rayPathName(RayPath path);  // "none", "ray-query", "rt-pipeline"
// `--rt-path`: auto takes ray query where the device has it, else the RT pipeline; query
// or pipeline hides the other one, so the tier policy and caps see the device that way.
enum class RayPathRequest : uint8_t { Auto, Query, Pipeline };
Result<RayPathRequest> parseRayPathRequest(std::string_view text);  // auto|query|pipeline

enum class RayTracing : uint8_t { Off, OnGpu, On };

struct DeviceDesc {
    int device_index = -1;    // -1: best by type (discrete > integrated > virtual > cpu)
    bool validation = false;  // also on with LANTERN_VALIDATION=1 or in debug builds
    bool quiet = false;       // no device line on stderr
    // For a window: the instance extensions the windowing system needs (SDL tells),
    // a callback that makes the surface once the instance exists, and swapchains.
    std::vector<std::string> instance_extensions;
    std::function<VkSurfaceKHR(VkInstance)> create_surface;
    // Tests of the out-of-memory paths: a memory allocation larger than this many bytes
    // fails with VK_ERROR_OUT_OF_DEVICE_MEMORY, as a full heap would. 0 = off.
    uint64_t simulated_allocation_limit = 0;
    // A tier that traces rays may run: enable acceleration structures (+ deferred host
    // operations), bufferDeviceAddress and one ray path when the device has them all. Off
    // (--tier raster, the host score's raster workload): none of them, exactly as on a
    // device that lacks them. OnGpu (a host's tier auto): not on a CPU device, where the
    // calibration would trade view size for rays (lavapipe: rt-shadows fits only at the
    // smallest scale); On (--tier rt-shadows, bench --tiers, caps): wherever the device can.
    RayTracing ray_tracing = RayTracing::Off;
    RayPathRequest rt_path = RayPathRequest::Auto;
    // Tests: features treated as absent (LANTERN_HIDE_FEATURES=ray-query,... adds to them).
    HiddenFeatures hidden;
    // On a CPU device, how the driver's render threads run once yieldCpuRendering() is
    // called (vk/CpuDriverThreads.h): kCpuDriverIdle (SCHED_IDLE), a nice value 1..19, or 0
    // to leave them. LANTERN_CPU_DRIVER_PRIORITY=idle|0..19 overrides it.
    int cpu_driver_priority = kCpuDriverIdle;
};

// Instance-level view used before a device is chosen (`lantern caps` lists all).
struct InstanceInfo {
    uint32_t loader_version = 0;
    bool validation = false;
    std::vector<PhysicalDeviceInfo> devices;
};

class Device {
public:
    static Result<std::unique_ptr<Device>> create(const DeviceDesc& desc);
    ~Device();
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    VkInstance instance() const { return m_instance; }
    VkPhysicalDevice physical() const { return m_info.handle; }
    VkDevice handle() const { return m_device; }
    VkQueue queue() const { return m_queue; }
    uint32_t queueFamily() const { return m_info.queue_family; }
    const PhysicalDeviceInfo& info() const { return m_info; }
    const InstanceInfo& instanceInfo() const { return m_instance_info; }
    bool validationEnabled() const { return m_messenger != VK_NULL_HANDLE; }
    // The ray path enabled at creation; None: no ray tracing extension is on.
    RayPath rayPath() const { return m_ray_path; }
    // VK_NULL_HANDLE when headless.
    VkSurfaceKHR surface() const { return m_surface; }
    // A CPU device's render threads drop to cpu_driver_priority, once (a no-op on a GPU,
    // and after the first call). A host calls it when it starts streaming: its calibration
    // and warm-up ran at normal priority, as must another host's on the same machine.
    const CpuDriverThreads& yieldCpuRendering();
    const CpuDriverThreads& cpuDriverThreads() const { return m_cpu_threads; }
    int cpuDriverPriority() const { return m_cpu_driver_priority; }

    // DeviceDesc::simulated_allocation_limit (0 = off), for vk/Resources.
    uint64_t simulatedAllocationLimit() const { return m_simulated_allocation_limit; }

    // UINT32_MAX when no memory type matches.
    uint32_t findMemoryType(uint32_t type_bits, VkMemoryPropertyFlags required,
                            VkMemoryPropertyFlags preferred = 0) const;

    // Validation messages of error severity since creation (or the last reset).
    uint32_t validationErrorCount() const { return m_validation_errors.load(); }
    // Every message (warnings too), for tests that demand a silent run.
    uint32_t validationMessageCount() const { return m_validation_any.load(); }
    std::vector<std::string> validationMessages() const;
    void resetValidationCounters();

private:
    Device() = default;
    Result<void> createInstance(bool validation, const std::vector<std::string>& extensions);
    Result<void> chooseDevice(int index, const HiddenFeatures& hidden);
    Result<void> createLogicalDevice();
    static VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(
        VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
        const VkDebugUtilsMessengerCallbackDataEXT* data, void* user);

    VkInstance m_instance = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT m_messenger = VK_NULL_HANDLE;
    VkSurfaceKHR m_surface = VK_NULL_HANDLE;
    VkDevice m_device = VK_NULL_HANDLE;
    VkQueue m_queue = VK_NULL_HANDLE;
    PhysicalDeviceInfo m_info;
    InstanceInfo m_instance_info;
    VkPhysicalDeviceMemoryProperties m_memory{};
    std::atomic<uint32_t> m_validation_errors{0};
    std::atomic<uint32_t> m_validation_any{0};
    mutable std::mutex m_messages_mutex;
    std::vector<std::string> m_messages;
    bool m_quiet = false;
    RayTracing m_ray_tracing = RayTracing::Off;
    RayPath m_ray_path = RayPath::None;
    uint64_t m_simulated_allocation_limit = 0;
    CpuDriverThreads m_cpu_threads;
    bool m_cpu_yielded = false;
    int m_cpu_driver_priority = 0;
};

// True when validation should be on: debug build, or LANTERN_VALIDATION=1.
bool validationRequestedByEnvironment();

}  // namespace lantern::vk
