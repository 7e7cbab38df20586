#include "engine/vk/vk_check.h"

#include <cctype>
#include <string_view>

namespace shafts {

const char* vk_result_name(VkResult result) {
  switch (result) {
#define NAME(r) \
  case r:       \
    return #r
    // Vulkan 1.0
    NAME(VK_SUCCESS);
    NAME(VK_NOT_READY);
    NAME(VK_TIMEOUT);
    NAME(VK_EVENT_SET);
    NAME(VK_EVENT_RESET);
    NAME(VK_INCOMPLETE);
    NAME(VK_ERROR_OUT_OF_HOST_MEMORY);
    NAME(VK_ERROR_OUT_OF_DEVICE_MEMORY);
    NAME(VK_ERROR_INITIALIZATION_FAILED);
    NAME(VK_ERROR_DEVICE_LOST);
    NAME(VK_ERROR_MEMORY_MAP_FAILED);
    NAME(VK_ERROR_LAYER_NOT_PRESENT);
    NAME(VK_ERROR_EXTENSION_NOT_PRESENT);
    NAME(VK_ERROR_FEATURE_NOT_PRESENT);
    NAME(VK_ERROR_INCOMPATIBLE_DRIVER);
    NAME(VK_ERROR_TOO_MANY_OBJECTS);
    NAME(VK_ERROR_FORMAT_NOT_SUPPORTED);
    NAME(VK_ERROR_FRAGMENTED_POOL);
    NAME(VK_ERROR_UNKNOWN);
    // Vulkan 1.1
    NAME(VK_ERROR_OUT_OF_POOL_MEMORY);
    NAME(VK_ERROR_INVALID_EXTERNAL_HANDLE);
    // Vulkan 1.2
    NAME(VK_ERROR_FRAGMENTATION);
    NAME(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS);
    // Vulkan 1.3
    NAME(VK_PIPELINE_COMPILE_REQUIRED);
    // Extensions a renderer with a window can meet.
    NAME(VK_ERROR_SURFACE_LOST_KHR);
    NAME(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR);
    NAME(VK_SUBOPTIMAL_KHR);
    NAME(VK_ERROR_OUT_OF_DATE_KHR);
    NAME(VK_ERROR_INCOMPATIBLE_DISPLAY_KHR);
    NAME(VK_ERROR_VALIDATION_FAILED_EXT);
    NAME(VK_ERROR_INVALID_SHADER_NV);
    NAME(VK_ERROR_INVALID_DRM_FORMAT_MODIFIER_PLANE_LAYOUT_EXT);
    NAME(VK_ERROR_NOT_PERMITTED_KHR);
    NAME(VK_ERROR_FULL_SCREEN_EXCLUSIVE_MODE_LOST_EXT);
    NAME(VK_THREAD_IDLE_KHR);
    NAME(VK_THREAD_DONE_KHR);
    NAME(VK_OPERATION_DEFERRED_KHR);
    NAME(VK_OPERATION_NOT_DEFERRED_KHR);
    NAME(VK_ERROR_COMPRESSION_EXHAUSTED_EXT);
#undef NAME
    default:
      return "VK_RESULT_UNKNOWN";
  }
}

namespace {

// "vkCreateImage(d.device, &info, nullptr, &image)" -> "vkCreateImage";
// "d.vkFoo(...)" -> "vkFoo". The message names the function, not its arguments.
std::string_view call_name(std::string_view call) {
  call = call.substr(0, call.find('('));
  while (!call.empty() && std::isspace(static_cast<unsigned char>(call.back())))
    call.remove_suffix(1);
  size_t start = call.size();
  while (start > 0) {
    char c = call[start - 1];
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) break;
    --start;
  }
  std::string_view name = call.substr(start);
  return name.empty() ? call : name;
}

}  // namespace

void vk_fail(VkResult result, const char* call, const char* file, int line) {
  std::string message = std::string(call_name(call)) + " failed: " + vk_result_name(result);
  if (std::string_view(vk_result_name(result)) == "VK_RESULT_UNKNOWN")
    message += " " + std::to_string(int(result));
  message += " (" + std::string(file) + ":" + std::to_string(line) + ")";
  throw VulkanError(message, result);
}

}  // namespace shafts
