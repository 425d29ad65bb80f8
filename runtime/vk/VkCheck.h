// VK_CHECK: always on, in every build. A Vulkan call that fails in a way we do not
// handle where it occurs is a bug or a lost device: print the expression, the
// VkResult's name and file:line, then abort. Expected results (SUBOPTIMAL,
// OUT_OF_DATE, NOT_READY, TIMEOUT) are handled at their call sites instead.
#pragma once

#include <vulkan/vulkan.h>

namespace lantern::vk {

const char* resultName(VkResult result);
[[noreturn]] void failCheck(const char* expression, VkResult result, const char* file, int line);

}  // namespace lantern::vk

#define VK_CHECK(expr)                                                             \
    do {                                                                           \
        VkResult vk_check_result_ = (expr);                                        \
        if (vk_check_result_ < 0)                                                  \
            ::lantern::vk::failCheck(#expr, vk_check_result_, __FILE__, __LINE__); \
    } while (0)
