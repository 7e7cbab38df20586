// Images and buffers: one VkDeviceMemory per resource (counts are small, a
// frame has a few dozen images), except the render graph's transient images,
// which it may bind at offsets of shared blocks (the alias phase,
// engine/graph/graph.h); every allocation counted for the bench's
// peak-memory report. Uploads and readbacks are one-shot submissions with
// synchronization2 barriers, for setup, tests and screenshots (not per frame).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/vk/device.h"

namespace shafts {

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;  // its own memory; null when bound into a shared block
  // The whole image: 2D, 2D_ARRAY when layers > 1, 3D for 3D images. Null
  // when the usage allows no view (transfer-only images).
  VkImageView view = VK_NULL_HANDLE;
  std::vector<VkImageView> layer_views;  // one 2D view per layer when layers > 1
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkImageType type = VK_IMAGE_TYPE_2D;
  VkExtent3D extent = {0, 0, 0};
  uint32_t layers = 1;
  VkImageUsageFlags usage = 0;
  VkImageAspectFlags aspect = 0;  // COLOR, or DEPTH (|STENCIL) for depth formats
  std::string name;
};

struct ImageCreateInfo {
  std::string name;
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkImageType type = VK_IMAGE_TYPE_2D;
  VkExtent3D extent = {1, 1, 1};  // depth > 1 only for 3D
  uint32_t layers = 1;
  VkImageUsageFlags usage = 0;
  VkImageCreateFlags flags = 0;
};

// Optimal tiling, one mip level, one sample, device-local memory, layout
// UNDEFINED. Throws (naming the image) when the format does not support the usage.
Image create_image(Device& device, const ImageCreateInfo& info);

// A place in a block of memory that images share (the caller owns the block).
struct SharedMemory {
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize offset = 0, size = 0;  // the bytes reserved for the image
  uint32_t memory_type = 0;           // the block's memory type index
};
// As create_image, but bound at `shared` when the image's requirements fit it
// (its size, alignment and memory types); otherwise with memory of its own,
// and *bound_shared (when given) says which happened.
Image create_image(Device& device, const ImageCreateInfo& info, const SharedMemory& shared,
                   bool* bound_shared = nullptr);

// What create_image will ask of memory for `info`, without creating it
// (vkGetDeviceImageMemoryRequirements): size, alignment and the index of the
// device-local memory type it would use.
struct ImageRequirements {
  VkDeviceSize size = 0, alignment = 1;
  uint32_t memory_type = 0;
};
ImageRequirements image_requirements(const Device& device, const ImageCreateInfo& info);
// A device-local block for images of `memory_type` to share.
VkDeviceMemory allocate_block(Device& device, VkDeviceSize size, uint32_t memory_type,
                              const char* name);
// Also drops cached framebuffers that use its views (invalidate_framebuffers).
void destroy_image(Device& device, Image& image);

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;  // persistently mapped when host visible (coherent: no flushes)
  VkDeviceSize size = 0;
  VkBufferUsageFlags usage = 0;
  std::string name;
};

// host_visible: HOST_VISIBLE | HOST_COHERENT memory, mapped; else DEVICE_LOCAL.
Buffer create_buffer(Device& device, std::string name, VkDeviceSize size, VkBufferUsageFlags usage,
                     bool host_visible);
void destroy_buffer(Device& device, Buffer& buffer);

// Fills a device-local buffer (usage must include TRANSFER_DST) through a
// staging buffer; then makes the data available to final_stages/final_access.
void upload_buffer(Device& device, Buffer& buffer, const void* data, size_t bytes,
                   VkPipelineStageFlags2 final_stages, VkAccessFlags2 final_access);

// Replaces the whole image (every layer, every depth slice) with tightly
// packed texels (bytes must be exactly the image's size) and leaves it in
// final_layout, visible to final_stages/final_access. The old contents are
// discarded; the first barrier waits for all earlier device work, so
// re-uploading an image the device has used is safe too. Usage needs TRANSFER_DST.
void upload_image(Device& device, Image& image, const void* data, size_t bytes,
                  VkImageLayout final_layout, VkPipelineStageFlags2 final_stages,
                  VkAccessFlags2 final_access);

// Copies one layer (or the whole of a 3D image) out, tightly packed. The image
// must be in current_layout, last written or read by last_stages/last_access;
// it is left in current_layout with a barrier whose destination scope is
// last_stages/last_access, so the caller's next barrier (source scope: the
// same stages) chains after the copy. Usage needs TRANSFER_SRC.
std::vector<uint8_t> readback_image(Device& device, const Image& image,
                                    VkImageLayout current_layout, VkPipelineStageFlags2 last_stages,
                                    VkAccessFlags2 last_access, uint32_t layer = 0);

// Bytes per texel as copied to a buffer (depth: the depth aspect). Throws for
// formats this project does not use.
uint32_t format_texel_size(VkFormat format);
VkImageAspectFlags format_aspect(VkFormat format);

// Raw texels to 4 floats per texel (RGBA; one-channel formats give (v, 0, 0, 1)).
// R16G16B16A16_SFLOAT, R32G32B32A32_SFLOAT, R8G8B8A8_UNORM, B8G8R8A8_UNORM (to
// RGBA order), R16G16_SFLOAT, R32G32_SFLOAT, R16_SFLOAT, R32_SFLOAT, R8_UNORM,
// D32_SFLOAT, D16_UNORM. Throws for others.
// (Half floats are converted with engine/core/image_io.h's half_to_float.)
std::vector<float> to_rgba32f(const std::vector<uint8_t>& texels, VkFormat format);

struct MemoryStats {
  VkDeviceSize current = 0, peak = 0;  // bytes of VkDeviceMemory, all heaps
};
MemoryStats device_memory_stats(const Device& device);

// The counted allocator the functions above use; for code that makes its own
// Vulkan resources (e.g. a swapchain-sized buffer). Throws when no memory type
// in requirements.memoryTypeBits has `properties`.
VkDeviceMemory allocate_memory(Device& device, const VkMemoryRequirements& requirements,
                               VkMemoryPropertyFlags properties, const char* name);
void free_memory(Device& device, VkDeviceMemory memory);

}  // namespace shafts
