// The render graph's access vocabulary: every way a pass may touch an image,
// and the one table that lowers each access to {stage mask, access mask,
// layout}. Stage and access are never derived from a layout.
#pragma once
#include <vulkan/vulkan_core.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shafts {

enum class Access : uint8_t {
  None,                     // not used (state of an image before its first use)
  SampledFragment,          // combined image sampler read in a fragment shader
  SampledVertex,            // combined image sampler read in a vertex shader
  SampledCompute,           // combined image sampler read in a compute shader
  DepthSampledFragment,     // depth image sampled (e.g. shadow-map compare) in a fragment shader
  DepthSampledCompute,      // depth image sampled in a compute shader
  StorageReadCompute,       // imageLoad in a compute shader
  StorageWriteCompute,      // imageStore of every texel in a compute shader (discards old contents)
  StorageReadWriteCompute,  // imageLoad + imageStore in a compute shader (keeps old contents)
  ColorAttachmentWrite,     // colour attachment, load op CLEAR or DONT_CARE (discards old contents)
  ColorAttachmentBlend,     // colour attachment, load op LOAD, blending reads what is there
  DepthAttachmentWrite,     // depth attachment with depth writes, load op CLEAR
  DepthAttachmentRead,      // depth attachment, depth test only, load op LOAD
  // The same for a depth-stencil image (both aspects, DEPTH_STENCIL_* layouts;
  // the depth-only layouts above must not name a stencil aspect).
  DepthStencilAttachmentWrite,  // depth and stencil writes, load op CLEAR
  DepthStencilAttachmentRead,   // depth and stencil tests only, load op LOAD
  TransferSrc,                  // copy source (readback, blit)
  TransferDst,                  // copy destination (upload, full overwrite)
  // Buffer accesses (Graph::read of an imported buffer): no layout, no image usage.
  VertexBufferRead,  // vertex attributes fetched by a draw
  IndexBufferRead,   // indices fetched by an indexed draw
  Count
};

struct AccessInfo {
  std::string_view name;
  VkPipelineStageFlags2 stages;
  VkAccessFlags2 access;
  VkImageLayout layout;
  bool reads;       // needs what was there before (so no discard, and a RAW dependency)
  bool writes;      // changes the contents
  bool attachment;  // used as a framebuffer attachment of a graphics pass
  bool depth;       // applies to depth-format images
  VkFormatFeatureFlags2 format_feature;  // what the image format must support
  VkImageUsageFlags usage;               // the image usage it requires
  bool stencil = false;  // applies to depth-stencil images (both aspects), and only to them
  bool buffer = false;   // applies to buffers, and only to them
};

// The table. Indexed by Access; constexpr so tests can reason about it.
const AccessInfo& access_info(Access a);
std::string_view access_name(Access a);

// Readable names of Vulkan flags for dumps (stable text: used in golden files).
std::string stage_names(VkPipelineStageFlags2 stages);
std::string access_mask_names(VkAccessFlags2 access);
std::string_view layout_name(VkImageLayout layout);
// The format's name without VK_FORMAT_ ("R32G32_SFLOAT"), for every format
// the Vulkan headers define; "UNKNOWN_FORMAT" for a value they do not.
std::string_view format_name(VkFormat format);
// The format named `name`, with or without the VK_FORMAT_ prefix.
std::optional<VkFormat> parse_format(std::string_view name);
bool is_depth_format(VkFormat format);
bool has_stencil_format(VkFormat format);  // a depth format with a stencil aspect

// The one table of texel sizes (nullopt for a format it does not list):
// bytes per texel in memory, every aspect (D32_SFLOAT_S8_UINT: 8, as drivers
// lay it out), for the graph's device-free memory estimate; and bytes per
// texel as a copy of the image reads it (a depth-stencil format's depth
// aspect: D32_SFLOAT_S8_UINT 4), for read-backs and uploads.
std::optional<uint32_t> format_texel_bytes(VkFormat format);
std::optional<uint32_t> format_copy_texel_bytes(VkFormat format);

}  // namespace shafts
