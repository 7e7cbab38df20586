#include "engine/vk/resources.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "engine/core/image_io.h"  // half_to_float
#include "engine/graph/access.h"
#include "engine/vk/barrier.h"
#include "engine/vk/vk_check.h"

namespace shafts {
namespace {

std::string format_text(VkFormat format) {
  std::string_view name = format_name(format);
  if (name == "UNKNOWN_FORMAT") return "VkFormat " + std::to_string(int(format));
  return std::string(name);
}

std::string hex(uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%x", v);
  return text;
}

// A view needs a usage that views serve; transfer-only images get none.
constexpr VkImageUsageFlags kViewUsage =
    VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
    VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT;

VkImageView create_view(Device& d, const Image& image, VkImageViewType type, uint32_t base_layer,
                        uint32_t layer_count, const std::string& name) {
  VkImageViewCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  info.image = image.image;
  info.viewType = type;
  info.format = image.format;
  info.subresourceRange = {image.aspect, 0, 1, base_layer, layer_count};
  VkImageView view = VK_NULL_HANDLE;
  VK_CHECK(vkCreateImageView(d.device, &info, nullptr, &view));
  set_debug_name(d, view, name.c_str());
  return view;
}

VkImageSubresourceLayers copy_layers(const Image& image, uint32_t base_layer, uint32_t count) {
  // Copies of depth/stencil images address one aspect; the depth one is what
  // this project reads and writes.
  VkImageAspectFlags aspect = (image.aspect & VK_IMAGE_ASPECT_DEPTH_BIT)
                                  ? VkImageAspectFlags(VK_IMAGE_ASPECT_DEPTH_BIT)
                                  : image.aspect;
  return {aspect, 0, base_layer, count};
}

size_t image_bytes(const Image& image, uint32_t layers) {
  return size_t(format_texel_size(image.format)) * image.extent.width * image.extent.height *
         image.extent.depth * layers;
}

uint32_t find_memory_type(const Device& d, uint32_t type_bits, VkMemoryPropertyFlags properties) {
  for (uint32_t i = 0; i < d.memory_properties.memoryTypeCount; ++i)
    if ((type_bits & (1u << i)) &&
        (d.memory_properties.memoryTypes[i].propertyFlags & properties) == properties)
      return i;
  return UINT32_MAX;
}

}  // namespace

VkDeviceMemory allocate_memory(Device& d, const VkMemoryRequirements& requirements,
                               VkMemoryPropertyFlags properties, const char* name) {
  uint32_t type = find_memory_type(d, requirements.memoryTypeBits, properties);
  if (type == UINT32_MAX)
    throw std::runtime_error(std::string("allocate_memory '") + name +
                             "': no memory type with the requested properties");
  VkMemoryAllocateInfo info = {VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  info.allocationSize = requirements.size;
  info.memoryTypeIndex = type;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateMemory(d.device, &info, nullptr, &memory));
  set_debug_name(d, memory, name);
  d.allocations.emplace_back(memory, requirements.size);
  d.memory_current += requirements.size;
  d.memory_peak = std::max(d.memory_peak, d.memory_current);
  return memory;
}

void free_memory(Device& d, VkDeviceMemory memory) {
  if (!memory) return;
  auto it = std::find_if(d.allocations.begin(), d.allocations.end(),
                         [&](const auto& a) { return a.first == memory; });
  if (it != d.allocations.end()) {
    d.memory_current -= it->second;
    d.allocations.erase(it);
  }
  vkFreeMemory(d.device, memory, nullptr);
}

MemoryStats device_memory_stats(const Device& d) { return {d.memory_current, d.memory_peak}; }

VkImageAspectFlags format_aspect(VkFormat format) {
  switch (format) {
    case VK_FORMAT_D16_UNORM:
    case VK_FORMAT_D32_SFLOAT:
    case VK_FORMAT_X8_D24_UNORM_PACK32:
      return VK_IMAGE_ASPECT_DEPTH_BIT;
    case VK_FORMAT_D16_UNORM_S8_UINT:
    case VK_FORMAT_D24_UNORM_S8_UINT:
    case VK_FORMAT_D32_SFLOAT_S8_UINT:
      return VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT;
    default:
      return VK_IMAGE_ASPECT_COLOR_BIT;
  }
}

uint32_t format_texel_size(VkFormat format) {
  if (std::optional<uint32_t> bytes = format_copy_texel_bytes(format)) return *bytes;
  throw std::runtime_error("format_texel_size: " + format_text(format) + " not handled");
}

namespace {

VkImageCreateInfo vk_image_info(const ImageCreateInfo& ci) {
  VkImageCreateInfo info = {VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  info.flags = ci.flags;
  info.imageType = ci.type;
  info.format = ci.format;
  info.extent = ci.extent;
  if (ci.type != VK_IMAGE_TYPE_3D) info.extent.depth = 1;
  info.mipLevels = 1;
  info.arrayLayers = ci.layers;
  info.samples = VK_SAMPLE_COUNT_1_BIT;
  info.tiling = VK_IMAGE_TILING_OPTIMAL;
  info.usage = ci.usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  info.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  return info;
}

Image create_image_impl(Device& d, const ImageCreateInfo& ci, const SharedMemory* shared,
                        bool* bound_shared) {
  if (bound_shared) *bound_shared = false;
  if (ci.type == VK_IMAGE_TYPE_3D && ci.layers != 1)
    throw std::runtime_error("create_image '" + ci.name + "': a 3D image has one layer");
  Image image;
  image.format = ci.format;
  image.type = ci.type;
  image.extent = ci.extent;
  if (ci.type != VK_IMAGE_TYPE_3D) image.extent.depth = 1;
  image.layers = ci.layers;
  image.usage = ci.usage;
  image.aspect = format_aspect(ci.format);
  image.name = ci.name;

  // Ask first, so an unsupported format/usage is a readable error rather
  // than a validation message (or a crash without the layer).
  VkImageFormatProperties limits;
  VkResult supported = vkGetPhysicalDeviceImageFormatProperties(
      d.physical, ci.format, ci.type, VK_IMAGE_TILING_OPTIMAL, ci.usage, ci.flags, &limits);
  if (supported == VK_ERROR_FORMAT_NOT_SUPPORTED)
    throw std::runtime_error("create_image '" + ci.name + "': " + format_text(ci.format) +
                             " does not support usage " + hex(ci.usage) + " on this device");
  vk_check(supported, "vkGetPhysicalDeviceImageFormatProperties", __FILE__, __LINE__);
  if (image.extent.width > limits.maxExtent.width ||
      image.extent.height > limits.maxExtent.height ||
      image.extent.depth > limits.maxExtent.depth || ci.layers > limits.maxArrayLayers)
    throw std::runtime_error("create_image '" + ci.name + "': extent or layer count too large");

  VkImageCreateInfo info = vk_image_info(ci);
  VK_CHECK(vkCreateImage(d.device, &info, nullptr, &image.image));
  set_debug_name(d, image.image, ci.name.c_str());

  try {
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(d.device, image.image, &req);
    // The shared place fits when the real requirements are no more than the
    // plan reserved: a driver may answer differently for a created image
    // than for its description; then the image gets memory of its own.
    const bool fits = shared && shared->memory &&
                      (req.memoryTypeBits & (1u << shared->memory_type)) &&
                      req.size <= shared->size && shared->offset % req.alignment == 0;
    if (fits) {
      VK_CHECK(vkBindImageMemory(d.device, image.image, shared->memory, shared->offset));
      if (bound_shared) *bound_shared = true;
    } else {
      std::string memory_name = ci.name + " memory";
      image.memory =
          allocate_memory(d, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, memory_name.c_str());
      VK_CHECK(vkBindImageMemory(d.device, image.image, image.memory, 0));
    }

    if (ci.usage & kViewUsage) {
      VkImageViewType type = ci.type == VK_IMAGE_TYPE_3D ? VK_IMAGE_VIEW_TYPE_3D
                             : ci.layers > 1             ? VK_IMAGE_VIEW_TYPE_2D_ARRAY
                                                         : VK_IMAGE_VIEW_TYPE_2D;
      image.view = create_view(d, image, type, 0, ci.layers, ci.name + " view");
      if (ci.layers > 1)
        for (uint32_t layer = 0; layer < ci.layers; ++layer)
          image.layer_views.push_back(create_view(d, image, VK_IMAGE_VIEW_TYPE_2D, layer, 1,
                                                  ci.name + " layer " + std::to_string(layer)));
    }
  } catch (...) {
    destroy_image(d, image);
    throw;
  }
  return image;
}

}  // namespace

Image create_image(Device& d, const ImageCreateInfo& ci) {
  return create_image_impl(d, ci, nullptr, nullptr);
}

Image create_image(Device& d, const ImageCreateInfo& ci, const SharedMemory& shared,
                   bool* bound_shared) {
  return create_image_impl(d, ci, &shared, bound_shared);
}

ImageRequirements image_requirements(const Device& d, const ImageCreateInfo& ci) {
  VkImageCreateInfo info = vk_image_info(ci);
  VkDeviceImageMemoryRequirements query = {VK_STRUCTURE_TYPE_DEVICE_IMAGE_MEMORY_REQUIREMENTS};
  query.pCreateInfo = &info;
  VkMemoryRequirements2 req = {VK_STRUCTURE_TYPE_MEMORY_REQUIREMENTS_2};
  vkGetDeviceImageMemoryRequirements(d.device, &query, &req);
  uint32_t type = find_memory_type(d, req.memoryRequirements.memoryTypeBits,
                                   VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  if (type == UINT32_MAX)
    throw std::runtime_error("image_requirements '" + ci.name + "': no device-local memory type");
  return {req.memoryRequirements.size, req.memoryRequirements.alignment, type};
}

VkDeviceMemory allocate_block(Device& d, VkDeviceSize size, uint32_t memory_type,
                              const char* name) {
  VkMemoryRequirements req = {size, 1, 1u << memory_type};
  return allocate_memory(d, req, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, name);
}

void destroy_image(Device& d, Image& image) {
  if (image.view) invalidate_framebuffers(d, image.view);
  for (VkImageView v : image.layer_views) invalidate_framebuffers(d, v);
  for (VkImageView v : image.layer_views) vkDestroyImageView(d.device, v, nullptr);
  if (image.view) vkDestroyImageView(d.device, image.view, nullptr);
  if (image.image) vkDestroyImage(d.device, image.image, nullptr);
  free_memory(d, image.memory);
  image = Image{};
}

Buffer create_buffer(Device& d, std::string name, VkDeviceSize size, VkBufferUsageFlags usage,
                     bool host_visible) {
  Buffer buffer;
  buffer.size = size;
  buffer.usage = usage;
  buffer.name = std::move(name);
  VkBufferCreateInfo info = {VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VK_CHECK(vkCreateBuffer(d.device, &info, nullptr, &buffer.buffer));
  set_debug_name(d, buffer.buffer, buffer.name.c_str());
  try {
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(d.device, buffer.buffer, &req);
    std::string memory_name = buffer.name + " memory";
    buffer.memory = allocate_memory(
        d, req,
        host_visible ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                     : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
        memory_name.c_str());
    VK_CHECK(vkBindBufferMemory(d.device, buffer.buffer, buffer.memory, 0));
    if (host_visible)
      VK_CHECK(vkMapMemory(d.device, buffer.memory, 0, VK_WHOLE_SIZE, 0, &buffer.mapped));
  } catch (...) {
    destroy_buffer(d, buffer);
    throw;
  }
  return buffer;
}

void destroy_buffer(Device& d, Buffer& buffer) {
  // vkFreeMemory unmaps implicitly.
  if (buffer.buffer) vkDestroyBuffer(d.device, buffer.buffer, nullptr);
  free_memory(d, buffer.memory);
  buffer = Buffer{};
}

void upload_buffer(Device& d, Buffer& buffer, const void* data, size_t bytes,
                   VkPipelineStageFlags2 final_stages, VkAccessFlags2 final_access) {
  if (bytes > buffer.size)
    throw std::runtime_error("upload_buffer '" + buffer.name + "': " + std::to_string(bytes) +
                             " bytes do not fit in " + std::to_string(buffer.size));
  if (!(buffer.usage & VK_BUFFER_USAGE_TRANSFER_DST_BIT))
    throw std::runtime_error("upload_buffer '" + buffer.name + "': usage lacks TRANSFER_DST");
  Buffer staging =
      create_buffer(d, buffer.name + " staging", bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  std::memcpy(staging.mapped, data, bytes);
  VkCommandBuffer cmd = begin_commands(d);
  // Earlier device use of the buffer (a re-upload) must finish first.
  VkBufferMemoryBarrier2 before = buffer_barrier(
      buffer.buffer, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, VK_ACCESS_2_MEMORY_WRITE_BIT,
      VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
  pipeline_barrier(cmd, {}, {&before, 1});
  VkBufferCopy region = {0, 0, bytes};
  vkCmdCopyBuffer(cmd, staging.buffer, buffer.buffer, 1, &region);
  VkBufferMemoryBarrier2 after =
      buffer_barrier(buffer.buffer, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                     final_stages, final_access);
  pipeline_barrier(cmd, {}, {&after, 1});
  try {
    submit_and_wait(d, cmd);
  } catch (...) {
    destroy_buffer(d, staging);
    throw;
  }
  destroy_buffer(d, staging);
}

void upload_image(Device& d, Image& image, const void* data, size_t bytes,
                  VkImageLayout final_layout, VkPipelineStageFlags2 final_stages,
                  VkAccessFlags2 final_access) {
  size_t expected = image_bytes(image, image.layers);
  if (bytes != expected)
    throw std::runtime_error("upload_image '" + image.name + "': " + std::to_string(bytes) +
                             " bytes given, the image has " + std::to_string(expected));
  if (!(image.usage & VK_IMAGE_USAGE_TRANSFER_DST_BIT))
    throw std::runtime_error("upload_image '" + image.name + "': usage lacks TRANSFER_DST");
  Buffer staging =
      create_buffer(d, image.name + " staging", bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  std::memcpy(staging.mapped, data, bytes);

  VkCommandBuffer cmd = begin_commands(d);
  // UNDEFINED discards the old contents; the source scope still waits for any
  // earlier device work on the image so a re-upload has no WAR/WAW hazard.
  VkImageMemoryBarrier2 to_dst = image_barrier(
      image.image, image_layers(image.aspect, 0, image.layers), VK_IMAGE_LAYOUT_UNDEFINED,
      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
      VK_ACCESS_2_MEMORY_WRITE_BIT, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT);
  pipeline_barrier(cmd, {&to_dst, 1});
  VkBufferImageCopy region = {};
  region.imageSubresource = copy_layers(image, 0, image.layers);
  region.imageExtent = image.extent;
  vkCmdCopyBufferToImage(cmd, staging.buffer, image.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                         &region);
  VkImageMemoryBarrier2 to_final = image_barrier(
      image.image, image_layers(image.aspect, 0, image.layers),
      VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, final_layout, VK_PIPELINE_STAGE_2_COPY_BIT,
      VK_ACCESS_2_TRANSFER_WRITE_BIT, final_stages, final_access);
  pipeline_barrier(cmd, {&to_final, 1});
  try {
    submit_and_wait(d, cmd);
  } catch (...) {
    destroy_buffer(d, staging);
    throw;
  }
  destroy_buffer(d, staging);
}

std::vector<uint8_t> readback_image(Device& d, const Image& image, VkImageLayout current_layout,
                                    VkPipelineStageFlags2 last_stages, VkAccessFlags2 last_access,
                                    uint32_t layer) {
  if (current_layout == VK_IMAGE_LAYOUT_UNDEFINED)
    throw std::runtime_error("readback_image '" + image.name +
                             "': layout UNDEFINED has no contents");
  if (layer >= image.layers)
    throw std::runtime_error("readback_image '" + image.name + "': layer " + std::to_string(layer) +
                             " of " + std::to_string(image.layers));
  if (!(image.usage & VK_IMAGE_USAGE_TRANSFER_SRC_BIT))
    throw std::runtime_error("readback_image '" + image.name + "': usage lacks TRANSFER_SRC");
  size_t bytes = image_bytes(image, 1);
  Buffer staging =
      create_buffer(d, image.name + " readback", bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);

  VkCommandBuffer cmd = begin_commands(d);
  VkImageMemoryBarrier2 to_src =
      image_barrier(image.image, image_layers(image.aspect, layer, 1), current_layout,
                    VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, last_stages, last_access,
                    VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT);
  pipeline_barrier(cmd, {&to_src, 1});
  VkBufferImageCopy region = {};
  region.imageSubresource = copy_layers(image, layer, 1);
  region.imageExtent = image.extent;
  vkCmdCopyImageToBuffer(cmd, image.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging.buffer, 1,
                         &region);
  // The copy's writes must be made visible to the host, fence or not.
  VkBufferMemoryBarrier2 to_host =
      buffer_barrier(staging.buffer, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                     VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT);
  // Back to the caller's layout. The copy only read, so no source access; the
  // destination scope is the caller's last use, which its next barrier names
  // as its source scope: the dependency chain then covers the copy too.
  VkImageMemoryBarrier2 back = image_barrier(
      image.image, image_layers(image.aspect, layer, 1), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
      current_layout, VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE, last_stages, last_access);
  pipeline_barrier(cmd, {&back, 1}, {&to_host, 1});
  std::vector<uint8_t> out;
  try {
    submit_and_wait(d, cmd);
    out.resize(bytes);
    std::memcpy(out.data(), staging.mapped, bytes);
  } catch (...) {
    destroy_buffer(d, staging);
    throw;
  }
  destroy_buffer(d, staging);
  return out;
}

std::vector<float> to_rgba32f(const std::vector<uint8_t>& texels, VkFormat format) {
  size_t size = format_texel_size(format);
  if (texels.size() % size != 0)
    throw std::runtime_error("to_rgba32f: byte count is not a whole number of texels");
  size_t n = texels.size() / size;
  std::vector<float> out(n * 4);
  const uint8_t* p = texels.data();
  auto f32 = [&](size_t offset) {
    float f;
    std::memcpy(&f, p + offset, 4);
    return f;
  };
  auto f16 = [&](size_t offset) {
    uint16_t h;
    std::memcpy(&h, p + offset, 2);
    return half_to_float(h);
  };
  for (size_t i = 0; i < n; ++i, p += size) {
    float* o = &out[i * 4];
    o[0] = o[1] = o[2] = 0.f;
    o[3] = 1.f;
    switch (format) {
      case VK_FORMAT_R16G16B16A16_SFLOAT:
        for (int c = 0; c < 4; ++c) o[c] = f16(2 * c);
        break;
      case VK_FORMAT_R32G32B32A32_SFLOAT:
        for (int c = 0; c < 4; ++c) o[c] = f32(4 * c);
        break;
      case VK_FORMAT_R8G8B8A8_UNORM:
        for (int c = 0; c < 4; ++c) o[c] = p[c] / 255.f;
        break;
      case VK_FORMAT_B8G8R8A8_UNORM:
        for (int c = 0; c < 4; ++c) o[c] = p[c == 3 ? 3 : 2 - c] / 255.f;
        break;
      case VK_FORMAT_R16G16_SFLOAT:
        o[0] = f16(0);
        o[1] = f16(2);
        break;
      case VK_FORMAT_R32G32_SFLOAT:
        o[0] = f32(0);
        o[1] = f32(4);
        break;
      case VK_FORMAT_R32G32_UINT: {
        uint32_t v[2];
        std::memcpy(v, p, 8);
        o[0] = float(v[0]);
        o[1] = float(v[1]);
        break;
      }
      case VK_FORMAT_R16_SFLOAT:
        o[0] = f16(0);
        break;
      case VK_FORMAT_R32_SFLOAT:
      case VK_FORMAT_D32_SFLOAT:
      case VK_FORMAT_D32_SFLOAT_S8_UINT:
        o[0] = f32(0);
        break;
      case VK_FORMAT_R8_UNORM:
        o[0] = p[0] / 255.f;
        break;
      case VK_FORMAT_D16_UNORM: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        o[0] = v / 65535.f;
        break;
      }
      default:
        throw std::runtime_error("to_rgba32f: " + format_text(format) + " not handled");
    }
  }
  return out;
}

}  // namespace shafts
