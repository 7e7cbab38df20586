// Pipeline barriers (synchronization2), filled in one place: every barrier
// here stays on its queue family (one queue) and covers mip level 0, the
// only level this project makes.
#pragma once
#include <vulkan/vulkan_core.h>

#include <span>

namespace shafts {

// `image`'s layers in `range` go from `old_layout` to `new_layout` once the
// work before has done `src_access` in `src_stages`, before any of
// `dst_stages` does `dst_access`.
VkImageMemoryBarrier2 image_barrier(VkImage image, const VkImageSubresourceRange& range,
                                    VkImageLayout old_layout, VkImageLayout new_layout,
                                    VkPipelineStageFlags2 src_stages, VkAccessFlags2 src_access,
                                    VkPipelineStageFlags2 dst_stages, VkAccessFlags2 dst_access);

// All of `buffer`, once the work before has done `src_access` in
// `src_stages`, before any of `dst_stages` does `dst_access`.
VkBufferMemoryBarrier2 buffer_barrier(VkBuffer buffer, VkPipelineStageFlags2 src_stages,
                                      VkAccessFlags2 src_access, VkPipelineStageFlags2 dst_stages,
                                      VkAccessFlags2 dst_access);

// Layers [base_layer, base_layer + layer_count) of mip level 0, in `aspect`.
VkImageSubresourceRange image_layers(VkImageAspectFlags aspect, uint32_t base_layer,
                                     uint32_t layer_count);

// Records the barriers as one vkCmdPipelineBarrier2.
void pipeline_barrier(VkCommandBuffer cmd, std::span<const VkImageMemoryBarrier2> images,
                      std::span<const VkBufferMemoryBarrier2> buffers = {});

}  // namespace shafts
