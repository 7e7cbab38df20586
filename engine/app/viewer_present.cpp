#include "engine/app/viewer_present.h"

#include <imgui.h>

#include <algorithm>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <vector>

#include "engine/core/image_io.h"
#include "engine/vk/barrier.h"
#include "engine/vk/pipelines.h"
#include "engine/vk/vk_check.h"

// GLFW after Vulkan's header, so that it declares glfwCreateWindowSurface.
#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>

namespace shafts {
namespace fs = std::filesystem;
namespace {

std::string g_glfw_error;

void check_imgui_vk(VkResult r) {
  if (r != VK_SUCCESS) vk_fail(r, "Dear ImGui Vulkan backend", __FILE__, __LINE__);
}

void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                   VkPipelineStageFlags2 src_stages, VkAccessFlags2 src_access,
                   VkPipelineStageFlags2 dst_stages, VkAccessFlags2 dst_access) {
  VkImageMemoryBarrier2 b =
      shafts::image_barrier(image, image_layers(VK_IMAGE_ASPECT_COLOR_BIT, 0, 1), from, to,
                            src_stages, src_access, dst_stages, dst_access);
  pipeline_barrier(cmd, {&b, 1});
}

void create_window_swapchain(WindowPresenter& w, Device& d) {
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(w.window, &fw, &fh);
  create_swapchain(d, w.surface, {uint32_t(std::max(fw, 1)), uint32_t(std::max(fh, 1))}, w.vsync,
                   w.swapchain);
}

}  // namespace

void open_window(WindowPresenter& w, const std::string& title, int width, int height,
                 DeviceOptions& device) {
  glfwSetErrorCallback([](int, const char* text) { g_glfw_error = text ? text : ""; });
  if (!glfwInit())
    throw std::runtime_error("view: cannot open a window (" + g_glfw_error +
                             "); without a display run it under xvfb-run");
  if (!glfwVulkanSupported())
    throw std::runtime_error("view: GLFW finds no Vulkan loader for window surfaces");
  uint32_t count = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&count);
  if (!extensions) throw std::runtime_error("view: no Vulkan surface extension for this display");
  device.instance_extensions.assign(extensions, extensions + count);
  device.swapchain = true;

  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  w.window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!w.window) throw std::runtime_error("view: glfwCreateWindow failed: " + g_glfw_error);
}

std::unique_ptr<Renderer> open_renderer(WindowPresenter& w, DeviceOptions& device) {
  std::unique_ptr<Renderer> renderer;
  auto open = [&](const DeviceOptions& o) {
    renderer = std::make_unique<Renderer>(o);
    VK_CHECK(glfwCreateWindowSurface(renderer->device().instance, w.window, nullptr, &w.surface));
    VkBool32 ok = VK_FALSE;
    const Device& dev = renderer->device();
    VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(dev.physical, dev.queue_family, w.surface, &ok));
    return ok == VK_TRUE;
  };
  auto close = [&] {
    vkDestroySurfaceKHR(renderer->device().instance, w.surface, nullptr);
    w.surface = VK_NULL_HANDLE;
    renderer.reset();
  };
  // A GPU under a virtual X server may not present to its window.
  if (!open(device) && device.selector.empty()) {
    std::string first = renderer->device().properties.deviceName;
    close();
    size_t count = list_devices().size();
    bool found = false;
    for (size_t i = 0; i < count && !found; ++i) {
      DeviceOptions o = device;
      o.selector = std::to_string(i);
      try {
        found = open(o);
      } catch (const std::exception&) {  // unsupported device: try the next
        renderer.reset();
        continue;
      }
      if (found) {
        device.selector = o.selector;
        std::cerr << "view: " << first << " cannot present to the window; using device " << i
                  << " (" << renderer->device().properties.deviceName << ")\n";
      } else {
        close();
      }
    }
    if (!found) throw std::runtime_error("view: no Vulkan device can present to the window");
  }
  create_window_swapchain(w, renderer->device());
  return renderer;
}

void start_ui(WindowPresenter& w, Device& d) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the working directory
  io.LogFilename = nullptr;
  ImGui::StyleColorsDark();
  if (!ImGui_ImplGlfw_InitForVulkan(w.window, true))
    throw std::runtime_error("view: Dear ImGui's GLFW backend failed to start");
  w.imgui_glfw = true;

  VkDescriptorPoolSize sizes[] = {{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4}};
  VkDescriptorPoolCreateInfo pool = {VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pool.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  pool.maxSets = 4;
  pool.poolSizeCount = 1;
  pool.pPoolSizes = sizes;
  VK_CHECK(vkCreateDescriptorPool(d.device, &pool, nullptr, &w.imgui_pool));

  // The UI pass draws over the blitted frame: LOAD, and no layout change
  // inside (the barriers around it do them, as everywhere in the project).
  w.ui_pass = get_render_pass(d,
                              {{w.swapchain.format.format, VK_ATTACHMENT_LOAD_OP_LOAD,
                                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}},
                              std::nullopt);
  ImGui_ImplVulkan_InitInfo info = {};
  info.Instance = d.instance;
  info.PhysicalDevice = d.physical;
  info.Device = d.device;
  info.QueueFamily = d.queue_family;
  info.Queue = d.queue;
  info.DescriptorPool = w.imgui_pool;
  info.Subpass = 0;
  info.MinImageCount = w.swapchain.min_image_count;
  info.ImageCount = uint32_t(w.swapchain.images.size());
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = check_imgui_vk;
  // The backend's API changed under Debian's packages: 1.90.2 takes the render
  // pass in the init info; since 1.90 the backend records and submits the font
  // upload itself (Debian 13 has 1.90.1, Debian 12 1.86).
#if IMGUI_VERSION_NUM >= 19020
  info.RenderPass = w.ui_pass;
  const bool started = ImGui_ImplVulkan_Init(&info);
#else
  const bool started = ImGui_ImplVulkan_Init(&info, w.ui_pass);
#endif
  if (!started) throw std::runtime_error("view: Dear ImGui's Vulkan backend failed to start");
  w.imgui_vulkan = true;
#if IMGUI_VERSION_NUM >= 19000
  if (!ImGui_ImplVulkan_CreateFontsTexture())
    throw std::runtime_error("view: Dear ImGui's Vulkan backend could not upload its font");
#else
  VkCommandBuffer cmd = begin_commands(d);
  ImGui_ImplVulkan_CreateFontsTexture(cmd);
  submit_and_wait(d, cmd);
  ImGui_ImplVulkan_DestroyFontUploadObjects();
#endif
}

void fit_swapchain(WindowPresenter& w, Device& d) {
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(w.window, &fw, &fh);
  while ((fw == 0 || fh == 0) && !glfwWindowShouldClose(w.window)) {  // minimised
    glfwWaitEvents();
    glfwGetFramebufferSize(w.window, &fw, &fh);
  }
  if (!w.swapchain_stale && uint32_t(fw) == w.swapchain.extent.width &&
      uint32_t(fh) == w.swapchain.extent.height)
    return;
  VkFormat before = w.swapchain.format.format;
  create_window_swapchain(w, d);
  if (w.swapchain.format.format != before)
    throw std::runtime_error("view: the window's surface format changed");
  ImGui_ImplVulkan_SetMinImageCount(w.swapchain.min_image_count);
  w.swapchain_stale = false;
}

void close_window(WindowPresenter& w, std::unique_ptr<Renderer>& renderer) {
  if (renderer) {
    Device& d = renderer->device();
    vkDeviceWaitIdle(d.device);
    if (w.imgui_vulkan) ImGui_ImplVulkan_Shutdown();
    if (w.imgui_pool) vkDestroyDescriptorPool(d.device, w.imgui_pool, nullptr);
    if (w.capture.buffer) destroy_buffer(d, w.capture);
    if (w.kept.image) destroy_image(d, w.kept);
    destroy_swapchain(d, w.swapchain);
    if (w.surface) vkDestroySurfaceKHR(d.instance, w.surface, nullptr);
  }
  if (w.imgui_glfw) ImGui_ImplGlfw_Shutdown();
  if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
  renderer.reset();
  if (w.window) glfwDestroyWindow(w.window);
  glfwTerminate();
}

void begin_ui_frame() {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void ensure_kept(WindowPresenter& w, Device& d, uint32_t width, uint32_t height) {
  if (w.kept.image && w.kept.extent.width == width && w.kept.extent.height == height) return;
  if (w.kept.image) destroy_image(d, w.kept);  // every earlier submit has been waited for
  ImageCreateInfo info;
  info.name = "viewer shown frame";
  info.format = VK_FORMAT_R8G8B8A8_UNORM;  // the output pass's ldr (sRGB-encoded codes)
  info.extent = {width, height, 1};
  info.usage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  w.kept = create_image(d, info);
  w.kept_layout = VK_IMAGE_LAYOUT_UNDEFINED;
  w.kept_extent = {0, 0};
}

void copy_to_kept(WindowPresenter& w, VkCommandBuffer cmd, const Image& ldr) {
  if (ldr.format != w.kept.format)
    throw std::logic_error("view: the frame's ldr is not RGBA8; the shown copy needs its format");
  // After the blits of earlier submits that read it (WAR: an execution dependency).
  image_barrier(cmd, w.kept.image, w.kept_layout, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_2_BLIT_BIT, 0, VK_PIPELINE_STAGE_2_COPY_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT);
  VkImageCopy region = {};
  region.srcSubresource = region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.extent = {ldr.extent.width, ldr.extent.height, 1};
  vkCmdCopyImage(cmd, ldr.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, w.kept.image,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
  image_barrier(cmd, w.kept.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_BLIT_BIT,
                VK_ACCESS_2_TRANSFER_READ_BIT);
  w.kept_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  w.kept_extent = {ldr.extent.width, ldr.extent.height};
}

void record_present(WindowPresenter& w, Device& d, VkCommandBuffer cmd, GpuTimer* timer,
                    uint32_t index, bool capture) {
  VkImage target = w.swapchain.images[index];
  VkExtent2D ext = w.swapchain.extent;
  if (timer) timer->begin(cmd, "present + ui");
  begin_label(d, cmd, "present + ui");
  // The submit waits for the acquire at BLIT; this barrier's source scope is
  // the same stage, so the layout change happens after the image is ours.
  image_barrier(cmd, target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_PIPELINE_STAGE_2_BLIT_BIT, 0, VK_PIPELINE_STAGE_2_BLIT_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT);
  VkImageBlit region = {};
  region.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.srcOffsets[1] = {int32_t(w.kept_extent.width), int32_t(w.kept_extent.height), 1};
  region.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.dstOffsets[1] = {int32_t(ext.width), int32_t(ext.height), 1};
  bool same = w.kept_extent.width == ext.width && w.kept_extent.height == ext.height;
  // RGBA8 -> BGRA8 (or RGBA8): the blit swizzles and keeps the sRGB-encoded codes.
  // Linear on the sRGB-encoded codes, as the full-size blit with --scale was.
  vkCmdBlitImage(cmd, w.kept.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, target,
                 VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region,
                 same ? VK_FILTER_NEAREST : VK_FILTER_LINEAR);
  image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_PIPELINE_STAGE_2_BLIT_BIT,
                VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT);

  VkFramebuffer fb =
      get_framebuffer(d, w.ui_pass, {w.swapchain.views[index]}, ext.width, ext.height);
  VkRenderPassBeginInfo begin = {VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  begin.renderPass = w.ui_pass;
  begin.framebuffer = fb;
  begin.renderArea = {{0, 0}, ext};
  vkCmdBeginRenderPass(cmd, &begin, VK_SUBPASS_CONTENTS_INLINE);
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
  vkCmdEndRenderPass(cmd);

  if (capture) {
    image_barrier(
        cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
        VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
        VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
    VkBufferImageCopy copy = {};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {ext.width, ext.height, 1};
    vkCmdCopyImageToBuffer(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, w.capture.buffer, 1,
                           &copy);
    VkBufferMemoryBarrier2 host = buffer_barrier(
        w.capture.buffer, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
        VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
    pipeline_barrier(cmd, {}, {&host, 1});
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                  VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_COPY_BIT, 0,
                  VK_PIPELINE_STAGE_2_NONE, 0);
  } else {
    // Present waits on the semaphore signalled after ALL_COMMANDS.
    image_barrier(cmd, target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                  VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_2_NONE, 0);
  }
  end_label(d, cmd);
  if (timer) timer->end(cmd);
}

bool present_kept(WindowPresenter& w, Device& d, bool capture) {
  uint32_t index = 0;
  if (acquire_image(d, w.swapchain, &index) == AcquireResult::OutOfDate) return false;
  VkCommandBuffer cmd = begin_commands(d);
  record_present(w, d, cmd, nullptr, index, capture);
  submit_and_wait(
      d, cmd, {w.swapchain.acquired, VK_PIPELINE_STAGE_2_BLIT_BIT, w.swapchain.rendered[index]});
  if (!present_image(d, w.swapchain, index)) w.swapchain_stale = true;
  return true;
}

void ensure_capture(WindowPresenter& w, Device& d) {
  if (!(w.swapchain.usage & VK_IMAGE_USAGE_TRANSFER_SRC_BIT))
    throw std::runtime_error("view: --capture-window: the window's images cannot be read");
  VkDeviceSize bytes = VkDeviceSize(w.swapchain.extent.width) * w.swapchain.extent.height * 4;
  if (w.capture.size < bytes) {
    if (w.capture.buffer) destroy_buffer(d, w.capture);
    w.capture = create_buffer(d, "window capture", bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  }
}

void save_capture(const WindowPresenter& w, const fs::path& png) {
  VkExtent2D ext = w.swapchain.extent;
  const uint8_t* src = static_cast<const uint8_t*>(w.capture.mapped);
  std::vector<uint8_t> rgba(size_t(ext.width) * ext.height * 4);
  bool bgra = w.swapchain.format.format == VK_FORMAT_B8G8R8A8_UNORM ||
              w.swapchain.format.format == VK_FORMAT_B8G8R8A8_SRGB;
  for (size_t i = 0; i < rgba.size(); i += 4) {
    rgba[i + 0] = src[i + (bgra ? 2 : 0)];
    rgba[i + 1] = src[i + 1];
    rgba[i + 2] = src[i + (bgra ? 0 : 2)];
    rgba[i + 3] = 255;  // what the window shows is opaque
  }
  write_png_rgba8(png, ext.width, ext.height, rgba);
  std::cout << "view: saved the window to " << png.string() << std::endl;
}

std::string save_screenshot(const fs::path& png, const RenderResult& r) {
  fs::path exr = fs::path(png).replace_extension(".exr");
  write_png_rgba8(png, r.ldr.width, r.ldr.height, r.ldr.rgba);
  write_exr(exr, r.hdr);
  std::cout << "view: saved " << png.string() << " and " << exr.string() << std::endl;
  return "saved " + png.string() + " and " + exr.filename().string();
}

fs::path next_screenshot_path(int& counter) {
  fs::path png;
  do {
    png = "shafts-view-" + std::to_string(++counter) + ".png";
  } while (fs::exists(png));
  return png;
}

}  // namespace shafts
