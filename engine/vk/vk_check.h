// Vulkan error checking. VK_CHECK is on in every build type: a failed call is
// never silently ignored, it throws shafts::VulkanError with one line that
// names the call, the result and the place:
//   vkCreateImage failed: VK_ERROR_OUT_OF_DEVICE_MEMORY (engine/vk/resources.cpp:42)
#pragma once
#include <vulkan/vulkan_core.h>

#include <stdexcept>
#include <string>

namespace shafts {

struct VulkanError : std::runtime_error {
  VulkanError(const std::string& what, VkResult r) : std::runtime_error(what), result(r) {}
  VkResult result;
};

// "VK_ERROR_DEVICE_LOST"; every core 1.3 result plus the KHR/EXT ones this
// project can meet (surface, swapchain). Unknown values give "VK_RESULT_UNKNOWN".
const char* vk_result_name(VkResult result);

[[noreturn]] void vk_fail(VkResult result, const char* call, const char* file, int line);

// Anything but VK_SUCCESS throws: callers that expect another success code
// (VK_SUBOPTIMAL_KHR from a present, VK_TIMEOUT from a bounded wait,
// VK_INCOMPLETE) check the result themselves instead of using VK_CHECK.
inline void vk_check(VkResult result, const char* call, const char* file, int line) {
  if (result != VK_SUCCESS) vk_fail(result, call, file, line);
}

}  // namespace shafts

#define VK_CHECK(call) ::shafts::vk_check((call), #call, __FILE__, __LINE__)
