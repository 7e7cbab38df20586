#include "engine/graph/access.h"

#include <array>
#include <string>

namespace shafts {
namespace {

constexpr VkPipelineStageFlags2 kFragment = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT;
constexpr VkPipelineStageFlags2 kVertex = VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT;
constexpr VkPipelineStageFlags2 kCompute = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
constexpr VkPipelineStageFlags2 kColorOut = VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT;
constexpr VkPipelineStageFlags2 kDepthTests =
    VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
constexpr VkPipelineStageFlags2 kTransfer = VK_PIPELINE_STAGE_2_TRANSFER_BIT;

constexpr VkFormatFeatureFlags2 kSampled = VK_FORMAT_FEATURE_2_SAMPLED_IMAGE_BIT;
constexpr VkFormatFeatureFlags2 kStorage = VK_FORMAT_FEATURE_2_STORAGE_IMAGE_BIT;

// The one table. Each row: how the access is synchronised (stages, access
// mask), which layout the image must be in, whether it needs the old contents
// (reads) and changes them (writes), and what format feature and image usage it
// requires. Read-only depth uses share DEPTH_READ_ONLY_OPTIMAL, so sampling a
// shadow map after a depth-test-only pass needs no barrier.
constexpr std::array<AccessInfo, size_t(Access::Count)> kTable = {{
    {"None", VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE, VK_IMAGE_LAYOUT_UNDEFINED, false, false,
     false, false, 0, 0},
    {"SampledFragment", kFragment, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, true, false, false, false, kSampled,
     VK_IMAGE_USAGE_SAMPLED_BIT},
    {"SampledVertex", kVertex, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, true, false, false, false, kSampled,
     VK_IMAGE_USAGE_SAMPLED_BIT},
    {"SampledCompute", kCompute, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
     VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, true, false, false, false, kSampled,
     VK_IMAGE_USAGE_SAMPLED_BIT},
    {"DepthSampledFragment", kFragment, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
     VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL, true, false, false, true, kSampled,
     VK_IMAGE_USAGE_SAMPLED_BIT},
    {"DepthSampledCompute", kCompute, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT,
     VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL, true, false, false, true, kSampled,
     VK_IMAGE_USAGE_SAMPLED_BIT},
    {"StorageReadCompute", kCompute, VK_ACCESS_2_SHADER_STORAGE_READ_BIT, VK_IMAGE_LAYOUT_GENERAL,
     true, false, false, false, kStorage, VK_IMAGE_USAGE_STORAGE_BIT},
    {"StorageWriteCompute", kCompute, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, VK_IMAGE_LAYOUT_GENERAL,
     false, true, false, false, kStorage, VK_IMAGE_USAGE_STORAGE_BIT},
    {"StorageReadWriteCompute", kCompute,
     VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
     VK_IMAGE_LAYOUT_GENERAL, true, true, false, false, kStorage, VK_IMAGE_USAGE_STORAGE_BIT},
    {"ColorAttachmentWrite", kColorOut, VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
     VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, false, true, true, false,
     VK_FORMAT_FEATURE_2_COLOR_ATTACHMENT_BIT, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT},
    {"ColorAttachmentBlend", kColorOut,
     VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
     VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, true, true, true, false,
     VK_FORMAT_FEATURE_2_COLOR_ATTACHMENT_BLEND_BIT, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT},
    {"DepthAttachmentWrite", kDepthTests,
     VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
     VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, false, true, true, true,
     VK_FORMAT_FEATURE_2_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT},
    {"DepthAttachmentRead", kDepthTests, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT,
     VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL, true, false, true, true,
     VK_FORMAT_FEATURE_2_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT},
    {"DepthStencilAttachmentWrite", kDepthTests,
     VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
     VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, false, true, true, true,
     VK_FORMAT_FEATURE_2_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
     true},
    {"DepthStencilAttachmentRead", kDepthTests, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT,
     VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL, true, false, true, true,
     VK_FORMAT_FEATURE_2_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
     true},
    {"TransferSrc", kTransfer, VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
     true, false, false, false, VK_FORMAT_FEATURE_2_TRANSFER_SRC_BIT,
     VK_IMAGE_USAGE_TRANSFER_SRC_BIT},
    {"TransferDst", kTransfer, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
     false, true, false, false, VK_FORMAT_FEATURE_2_TRANSFER_DST_BIT,
     VK_IMAGE_USAGE_TRANSFER_DST_BIT},
    {"VertexBufferRead", VK_PIPELINE_STAGE_2_VERTEX_ATTRIBUTE_INPUT_BIT,
     VK_ACCESS_2_VERTEX_ATTRIBUTE_READ_BIT, VK_IMAGE_LAYOUT_UNDEFINED, true, false, false, false, 0,
     0, false, true},
    {"IndexBufferRead", VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT,
     VK_IMAGE_LAYOUT_UNDEFINED, true, false, false, false, 0, 0, false, true},
}};

template <class Flag>
std::string join_names(Flag flags, const std::pair<Flag, const char*>* names, size_t n,
                       const char* none) {
  if (flags == 0) return none;
  std::string out;
  for (size_t i = 0; i < n; ++i) {
    if ((flags & names[i].first) == names[i].first) {
      if (!out.empty()) out += '|';
      out += names[i].second;
      flags &= ~names[i].first;
    }
  }
  if (flags != 0) {
    if (!out.empty()) out += '|';
    out += "0x" + std::to_string(uint64_t(flags));
  }
  return out;
}

}  // namespace

const AccessInfo& access_info(Access a) { return kTable.at(size_t(a)); }
std::string_view access_name(Access a) { return access_info(a).name; }

std::string stage_names(VkPipelineStageFlags2 stages) {
  // Composite names first so EARLY|LATE prints as one word.
  static const std::pair<VkPipelineStageFlags2, const char*> kNames[] = {
      {kDepthTests, "FRAGMENT_TESTS"},
      {VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, "VERTEX_SHADER"},
      {VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT, "FRAGMENT_SHADER"},
      {VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT, "EARLY_FRAGMENT_TESTS"},
      {VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT, "LATE_FRAGMENT_TESTS"},
      {VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT, "COLOR_ATTACHMENT_OUTPUT"},
      {VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, "COMPUTE_SHADER"},
      {VK_PIPELINE_STAGE_2_TRANSFER_BIT, "TRANSFER"},
      {VK_PIPELINE_STAGE_2_HOST_BIT, "HOST"},
  };
  return join_names<VkPipelineStageFlags2>(stages, kNames, std::size(kNames), "NONE");
}

std::string access_mask_names(VkAccessFlags2 access) {
  static const std::pair<VkAccessFlags2, const char*> kNames[] = {
      {VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, "SHADER_SAMPLED_READ"},
      {VK_ACCESS_2_SHADER_STORAGE_READ_BIT, "SHADER_STORAGE_READ"},
      {VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT, "SHADER_STORAGE_WRITE"},
      {VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT, "COLOR_ATTACHMENT_READ"},
      {VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, "COLOR_ATTACHMENT_WRITE"},
      {VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT, "DEPTH_STENCIL_ATTACHMENT_READ"},
      {VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, "DEPTH_STENCIL_ATTACHMENT_WRITE"},
      {VK_ACCESS_2_TRANSFER_READ_BIT, "TRANSFER_READ"},
      {VK_ACCESS_2_TRANSFER_WRITE_BIT, "TRANSFER_WRITE"},
      {VK_ACCESS_2_HOST_READ_BIT, "HOST_READ"},
  };
  return join_names<VkAccessFlags2>(access, kNames, std::size(kNames), "NONE");
}

std::string_view layout_name(VkImageLayout layout) {
  switch (layout) {
    case VK_IMAGE_LAYOUT_UNDEFINED:
      return "UNDEFINED";
    case VK_IMAGE_LAYOUT_GENERAL:
      return "GENERAL";
    case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL:
      return "COLOR_ATTACHMENT_OPTIMAL";
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
      return "SHADER_READ_ONLY_OPTIMAL";
    case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL:
      return "DEPTH_ATTACHMENT_OPTIMAL";
    case VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL:
      return "DEPTH_READ_ONLY_OPTIMAL";
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL:
      return "DEPTH_STENCIL_ATTACHMENT_OPTIMAL";
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL:
      return "DEPTH_STENCIL_READ_ONLY_OPTIMAL";
    case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL:
      return "TRANSFER_SRC_OPTIMAL";
    case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL:
      return "TRANSFER_DST_OPTIMAL";
    default:
      return "OTHER_LAYOUT";
  }
}

namespace {

struct FormatName {
  VkFormat format;
  std::string_view name;
};
// Every format of the Vulkan headers built against (cmake/vk_format_names.cmake).
constexpr FormatName kFormatNames[] = {
#include "vk_format_names.inc"
};

}  // namespace

std::string_view format_name(VkFormat format) {
  for (const FormatName& f : kFormatNames)
    if (f.format == format) return f.name;
  return "UNKNOWN_FORMAT";
}

std::optional<VkFormat> parse_format(std::string_view name) {
  if (name.rfind("VK_FORMAT_", 0) == 0) name.remove_prefix(10);
  for (const FormatName& f : kFormatNames)
    if (f.name == name) return f.format;
  return std::nullopt;
}

bool is_depth_format(VkFormat format) {
  return format == VK_FORMAT_D32_SFLOAT || format == VK_FORMAT_D16_UNORM ||
         format == VK_FORMAT_D24_UNORM_S8_UINT || format == VK_FORMAT_D32_SFLOAT_S8_UINT ||
         format == VK_FORMAT_X8_D24_UNORM_PACK32;
}

bool has_stencil_format(VkFormat format) {
  return format == VK_FORMAT_D24_UNORM_S8_UINT || format == VK_FORMAT_D32_SFLOAT_S8_UINT ||
         format == VK_FORMAT_D16_UNORM_S8_UINT;
}

std::optional<uint32_t> format_texel_bytes(VkFormat format) {
  switch (format) {
    case VK_FORMAT_R8_UNORM:
    case VK_FORMAT_R8_UINT:
      return 1;
    case VK_FORMAT_R8G8_UNORM:
    case VK_FORMAT_R16_SFLOAT:
    case VK_FORMAT_R16_UNORM:
    case VK_FORMAT_D16_UNORM:
      return 2;
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_B8G8R8A8_UNORM:
    case VK_FORMAT_B8G8R8A8_SRGB:
    case VK_FORMAT_R16G16_SFLOAT:
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_R32_UINT:
    case VK_FORMAT_B10G11R11_UFLOAT_PACK32:
    case VK_FORMAT_A2B10G10R10_UNORM_PACK32:
    case VK_FORMAT_D32_SFLOAT:
    case VK_FORMAT_X8_D24_UNORM_PACK32:
    case VK_FORMAT_D24_UNORM_S8_UINT:
      return 4;
    case VK_FORMAT_R16G16B16A16_SFLOAT:
    case VK_FORMAT_R16G16B16A16_UNORM:
    case VK_FORMAT_R32G32_SFLOAT:
    case VK_FORMAT_R32G32_UINT:
    case VK_FORMAT_D32_SFLOAT_S8_UINT:
      return 8;
    case VK_FORMAT_R32G32B32A32_SFLOAT:
      return 16;
    default:
      return std::nullopt;
  }
}

std::optional<uint32_t> format_copy_texel_bytes(VkFormat format) {
  switch (format) {
    case VK_FORMAT_D32_SFLOAT_S8_UINT:  // its depth aspect, which is what copies read
      return 4;
    case VK_FORMAT_D24_UNORM_S8_UINT:  // its depth aspect, copied as 4 bytes
      return 4;
    default:
      return format_texel_bytes(format);
  }
}

}  // namespace shafts
