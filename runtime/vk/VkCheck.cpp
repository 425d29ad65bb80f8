#include "vk/VkCheck.h"

#include <cstdio>
#include <cstdlib>

namespace lantern::vk {

const char* resultName(VkResult result) {
    switch (result) {
#define LANTERN_CASE(name) \
    case name:             \
        return #name;
        LANTERN_CASE(VK_SUCCESS)
        LANTERN_CASE(VK_NOT_READY)
        LANTERN_CASE(VK_TIMEOUT)
        LANTERN_CASE(VK_EVENT_SET)
        LANTERN_CASE(VK_EVENT_RESET)
        LANTERN_CASE(VK_INCOMPLETE)
        LANTERN_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        LANTERN_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        LANTERN_CASE(VK_ERROR_INITIALIZATION_FAILED)
        LANTERN_CASE(VK_ERROR_DEVICE_LOST)
        LANTERN_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        LANTERN_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        LANTERN_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        LANTERN_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        LANTERN_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        LANTERN_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        LANTERN_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        LANTERN_CASE(VK_ERROR_FRAGMENTED_POOL)
        LANTERN_CASE(VK_ERROR_UNKNOWN)
        LANTERN_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
        LANTERN_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
        LANTERN_CASE(VK_ERROR_FRAGMENTATION)
        LANTERN_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
        LANTERN_CASE(VK_PIPELINE_COMPILE_REQUIRED)
        LANTERN_CASE(VK_ERROR_SURFACE_LOST_KHR)
        LANTERN_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
        LANTERN_CASE(VK_SUBOPTIMAL_KHR)
        LANTERN_CASE(VK_ERROR_OUT_OF_DATE_KHR)
        LANTERN_CASE(VK_ERROR_VALIDATION_FAILED_EXT)
#undef LANTERN_CASE
        default:
            return "VK_RESULT_UNKNOWN";
    }
}

void failCheck(const char* expression, VkResult result, const char* file, int line) {
    std::fprintf(stderr, "VK_CHECK failed: %s returned %s (%d) at %s:%d\n", expression,
                 resultName(result), static_cast<int>(result), file, line);
    std::fflush(stderr);
    std::abort();
}

}  // namespace lantern::vk
