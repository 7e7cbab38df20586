// The viewer's window: GLFW, the device that presents to it, its swapchain,
// Dear ImGui's backends, the copy of the shown frame that every presented
// image is blitted from, and what a run saves of it (the screenshot, the
// window capture).
#pragma once
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/frame/renderer.h"
#include "engine/vk/device.h"
#include "engine/vk/resources.h"
#include "engine/vk/swapchain.h"

struct GLFWwindow;

namespace shafts {

struct WindowPresenter {
  GLFWwindow* window = nullptr;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  Swapchain swapchain;
  bool vsync = true;             // FIFO; off: MAILBOX/IMMEDIATE when offered
  bool swapchain_stale = false;  // a present found it suboptimal or out of date
  VkDescriptorPool imgui_pool = VK_NULL_HANDLE;
  VkRenderPass ui_pass = VK_NULL_HANDLE;
  bool imgui_glfw = false, imgui_vulkan = false;
  Buffer capture{};  // --capture-window's readback of the last presented image
  // The last rendered frame's ldr, copied out of the renderer's pool: every
  // presented image is blitted from here, so that a frame shown again while
  // the view is still needs no render. Full-resolution size; the frame uses
  // its top-left kept_extent.
  Image kept{};
  VkImageLayout kept_layout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkExtent2D kept_extent{0, 0};
};

// Opens a window of `width` x `height` and adds the window system's
// extensions and the swapchain to `device`; throws without a display.
void open_window(WindowPresenter& w, const std::string& title, int width, int height,
                 DeviceOptions& device);

// The renderer on the device `render` would pick or, when that one cannot
// present to the window and no --device was given, on the first one that
// can (`device`'s selector is set to it, for the final view); with the
// window's swapchain.
std::unique_ptr<Renderer> open_renderer(WindowPresenter& w, DeviceOptions& device);

// Dear ImGui with its GLFW and Vulkan backends, drawing in a pass of its own.
void start_ui(WindowPresenter& w, Device& d);

// Waits while the window is minimised and makes the swapchain anew when
// the window's size changed or a present found it stale.
void fit_swapchain(WindowPresenter& w, Device& d);

// Everything above, in the order it can be undone; the renderer goes with it.
void close_window(WindowPresenter& w, std::unique_ptr<Renderer>& renderer);

// A frame of Dear ImGui's backends begins; ImGui::Render ends it.
void begin_ui_frame();

// The shown copy at the full frame's size (made anew when it changes).
void ensure_kept(WindowPresenter& w, Device& d, uint32_t width, uint32_t height);
// Records the copy of a rendered frame's ldr into the shown copy.
void copy_to_kept(WindowPresenter& w, VkCommandBuffer cmd, const Image& ldr);
// Records the blit of the shown copy into swapchain image `index`
// (upscaled with a linear filter when it is smaller), the UI over it and,
// with `capture`, the image's readback into w.capture.
void record_present(WindowPresenter& w, Device& d, VkCommandBuffer cmd, GpuTimer* timer,
                    uint32_t index, bool capture);
// A frame shown again without a render (the view is still): the shown copy
// and the UI into a newly acquired image, in a submit of its own. False:
// the window is out of date (nothing was shown).
bool present_kept(WindowPresenter& w, Device& d, bool capture);

// The capture buffer, large enough for the window; throws when the
// window's images cannot be read.
void ensure_capture(WindowPresenter& w, Device& d);
// Writes the captured window as an opaque RGBA PNG.
void save_capture(const WindowPresenter& w, const std::filesystem::path& png);
// Writes the frame's PNG and, beside it, its EXR; returns the panel's message.
std::string save_screenshot(const std::filesystem::path& png, const RenderResult& r);
// The next free shafts-view-N.png in the working directory (F12's names).
std::filesystem::path next_screenshot_path(int& counter);

}  // namespace shafts
