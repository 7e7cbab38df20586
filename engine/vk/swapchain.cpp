#include "engine/vk/swapchain.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "engine/vk/pipelines.h"
#include "engine/vk/vk_check.h"

namespace shafts {
namespace {

VkSurfaceFormatKHR pick_format(const Device& d, VkSurfaceKHR surface, bool* srgb_fallback) {
  uint32_t count = 0;
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(d.physical, surface, &count, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(count);
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(d.physical, surface, &count, formats.data()));
  if (formats.empty()) throw std::runtime_error("swapchain: the surface offers no formats");
  *srgb_fallback = false;
  for (VkFormat want :
       {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_A8B8G8R8_UNORM_PACK32}) {
    for (const VkSurfaceFormatKHR& f : formats)
      if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return f;
  }
  *srgb_fallback = true;
  return formats[0];
}

VkPresentModeKHR pick_present_mode(const Device& d, VkSurfaceKHR surface, bool vsync) {
  if (vsync) return VK_PRESENT_MODE_FIFO_KHR;  // always supported
  uint32_t count = 0;
  VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(d.physical, surface, &count, nullptr));
  std::vector<VkPresentModeKHR> modes(count);
  VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(d.physical, surface, &count, modes.data()));
  for (VkPresentModeKHR want : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
    if (std::find(modes.begin(), modes.end(), want) != modes.end()) return want;
  return VK_PRESENT_MODE_FIFO_KHR;
}

VkSemaphore make_semaphore(const Device& d, const char* name) {
  VkSemaphoreCreateInfo info = {VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VkSemaphore s = VK_NULL_HANDLE;
  VK_CHECK(vkCreateSemaphore(d.device, &info, nullptr, &s));
  set_debug_name(d, s, name);
  return s;
}

void destroy_images(Device& d, Swapchain& s) {
  for (VkImageView v : s.views) {
    invalidate_framebuffers(d, v);
    vkDestroyImageView(d.device, v, nullptr);
  }
  for (VkSemaphore sem : s.rendered) vkDestroySemaphore(d.device, sem, nullptr);
  s.views.clear();
  s.rendered.clear();
  s.images.clear();
}

}  // namespace

void create_swapchain(Device& d, VkSurfaceKHR surface, VkExtent2D want, bool vsync, Swapchain& s) {
  VkBool32 supported = VK_FALSE;
  VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(d.physical, d.queue_family, surface, &supported));
  if (!supported)
    throw std::runtime_error("swapchain: queue family " + std::to_string(d.queue_family) + " of " +
                             d.properties.deviceName + " cannot present to the window");
  VkSurfaceCapabilitiesKHR caps;
  VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(d.physical, surface, &caps));

  s.surface = surface;
  s.format = pick_format(d, surface, &s.srgb_fallback);
  s.present_mode = pick_present_mode(d, surface, vsync);
  if (caps.currentExtent.width != UINT32_MAX) {
    s.extent = caps.currentExtent;
  } else {
    s.extent.width = std::clamp(want.width, caps.minImageExtent.width, caps.maxImageExtent.width);
    s.extent.height =
        std::clamp(want.height, caps.minImageExtent.height, caps.maxImageExtent.height);
  }
  s.min_image_count = std::max(caps.minImageCount + 1, 2u);
  if (caps.maxImageCount) s.min_image_count = std::min(s.min_image_count, caps.maxImageCount);
  s.usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  if ((caps.supportedUsageFlags & s.usage) != s.usage)
    throw std::runtime_error(
        "swapchain: the surface's images cannot be both blit targets and colour attachments");
  // Transfer source too when offered: the viewer can then read back what it
  // presented (--capture-window).
  s.usage |= caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT;

  VkSwapchainCreateInfoKHR info = {VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  info.surface = surface;
  info.minImageCount = s.min_image_count;
  info.imageFormat = s.format.format;
  info.imageColorSpace = s.format.colorSpace;
  info.imageExtent = s.extent;
  info.imageArrayLayers = 1;
  info.imageUsage = s.usage;
  info.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.preTransform = caps.currentTransform;
  info.compositeAlpha = (caps.supportedCompositeAlpha & VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR)
                            ? VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR
                            : VkCompositeAlphaFlagBitsKHR(caps.supportedCompositeAlpha &
                                                          -caps.supportedCompositeAlpha);
  info.presentMode = s.present_mode;
  info.clipped = VK_TRUE;
  VkSwapchainKHR old = s.swapchain;
  info.oldSwapchain = old;
  VkSwapchainKHR created = VK_NULL_HANDLE;
  VK_CHECK(vkCreateSwapchainKHR(d.device, &info, nullptr, &created));
  if (old) {
    // The old images may still be in use by the last frame's present.
    VK_CHECK(vkDeviceWaitIdle(d.device));
    destroy_images(d, s);
    vkDestroySwapchainKHR(d.device, old, nullptr);
  }
  s.swapchain = created;
  set_debug_name(d, VK_OBJECT_TYPE_SWAPCHAIN_KHR, uint64_t(created), "viewer swapchain");

  uint32_t count = 0;
  VK_CHECK(vkGetSwapchainImagesKHR(d.device, s.swapchain, &count, nullptr));
  s.images.resize(count);
  VK_CHECK(vkGetSwapchainImagesKHR(d.device, s.swapchain, &count, s.images.data()));
  for (uint32_t i = 0; i < count; ++i) {
    std::string name = "swapchain image " + std::to_string(i);
    set_debug_name(d, s.images[i], name.c_str());
    VkImageViewCreateInfo view = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    view.image = s.images[i];
    view.viewType = VK_IMAGE_VIEW_TYPE_2D;
    view.format = s.format.format;
    view.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView v = VK_NULL_HANDLE;
    VK_CHECK(vkCreateImageView(d.device, &view, nullptr, &v));
    set_debug_name(d, v, name.c_str());
    s.views.push_back(v);
    s.rendered.push_back(make_semaphore(d, ("rendered " + std::to_string(i)).c_str()));
  }
  if (!s.acquired) s.acquired = make_semaphore(d, "image acquired");
}

void destroy_swapchain(Device& d, Swapchain& s) {
  if (!d.device) return;
  vkDeviceWaitIdle(d.device);
  destroy_images(d, s);
  if (s.swapchain) vkDestroySwapchainKHR(d.device, s.swapchain, nullptr);
  if (s.acquired) vkDestroySemaphore(d.device, s.acquired, nullptr);
  s = Swapchain{};
}

AcquireResult acquire_image(Device& d, Swapchain& s, uint32_t* index) {
  VkResult r =
      vkAcquireNextImageKHR(d.device, s.swapchain, UINT64_MAX, s.acquired, VK_NULL_HANDLE, index);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) return AcquireResult::OutOfDate;
  if (r != VK_SUBOPTIMAL_KHR) VK_CHECK(r);  // suboptimal: usable now, recreated after present
  return AcquireResult::Ok;
}

bool present_image(Device& d, Swapchain& s, uint32_t index) {
  VkPresentInfoKHR info = {VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  info.waitSemaphoreCount = 1;
  info.pWaitSemaphores = &s.rendered[index];
  info.swapchainCount = 1;
  info.pSwapchains = &s.swapchain;
  info.pImageIndices = &index;
  VkResult r = vkQueuePresentKHR(d.queue, &info);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) return false;
  VK_CHECK(r);
  return true;
}

}  // namespace shafts
