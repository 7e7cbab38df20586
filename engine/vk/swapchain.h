// The viewer's swapchain: images to present the frame in, and the
// semaphores that order acquire -> frame -> present.
//
// The frame itself is rendered offscreen by the render graph (RGBA16F, then
// the output pass's RGBA8 sRGB-encoded `ldr`); the viewer blits `ldr` into
// the acquired image. So the swapchain format is an 8-bit UNORM one
// (B8G8R8A8_UNORM first: lavapipe offers only BGRA8), whose bytes the blit
// copies unchanged, with the channel swizzle; an _SRGB format would encode
// the already encoded values a second time, and is used only when nothing
// else is offered (then the picture is too bright, and `srgb_fallback` says so).
//
// Semaphores: one "acquired" semaphore (the viewer waits for each frame's
// fence, so it is free again by the next acquire) and one "rendered"
// semaphore per image (a present may still wait on the previous one when the
// next frame signals, until that image is acquired again).
#pragma once
#include <vulkan/vulkan_core.h>

#include <vector>

#include "engine/vk/device.h"

namespace shafts {

struct Swapchain {
  VkSurfaceKHR surface = VK_NULL_HANDLE;  // not owned
  VkSwapchainKHR swapchain = VK_NULL_HANDLE;
  VkSurfaceFormatKHR format{};
  VkPresentModeKHR present_mode = VK_PRESENT_MODE_FIFO_KHR;
  VkExtent2D extent{0, 0};
  VkImageUsageFlags usage = 0;  // COLOR_ATTACHMENT | TRANSFER_DST (| TRANSFER_SRC when offered)
  uint32_t min_image_count = 0;
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkSemaphore> rendered;  // per image: the frame's submit signals, present waits
  VkSemaphore acquired = VK_NULL_HANDLE;
  bool srgb_fallback = false;
};

// Creates (or, with `old` holding one, recreates in place) the swapchain for
// `surface` at `want` (used when the surface leaves the extent to the
// application). vsync: FIFO; else MAILBOX or IMMEDIATE when offered.
// Throws when the queue family cannot present to the surface.
void create_swapchain(Device& device, VkSurfaceKHR surface, VkExtent2D want, bool vsync,
                      Swapchain& swapchain);
void destroy_swapchain(Device& device, Swapchain& swapchain);

enum class AcquireResult { Ok, OutOfDate };
// Acquires the next image (signalling `acquired`); OutOfDate: recreate and retry.
AcquireResult acquire_image(Device& device, Swapchain& swapchain, uint32_t* index);
// Presents `index` after its `rendered` semaphore; false: out of date or
// suboptimal (recreate before the next frame).
bool present_image(Device& device, Swapchain& swapchain, uint32_t index);

}  // namespace shafts
