// Shaders, pipelines, render passes, framebuffers and push descriptors.
//
// Graphics passes are recorded with classic VkRenderPass/VkFramebuffer
// objects, not dynamic rendering (vkCmdBeginRendering): Debian 12's
// validation layer (1.3.239) does not report synchronization hazards inside
// dynamic-rendering passes (measured), while it does inside render passes. The
// render passes made here do no synchronization work of their own: each has
// explicit external subpass dependencies with empty (NONE/0) masks, which
// replace the implicit ones, and initialLayout = subpass layout = finalLayout,
// so there are no implicit layout transitions. The render graph's barriers,
// recorded before vkCmdBeginRenderPass, do all of it, and a missing graph
// barrier shows up in synchronization validation.
//
// Every pipeline has one descriptor set layout (set 0) created with
// PUSH_DESCRIPTOR_BIT_KHR: passes bind with vkCmdPushDescriptorSetKHR through
// DescriptorWriter, so there are no descriptor pools or sets to manage.
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/vk/device.h"
#include "engine/vk/resources.h"

namespace shafts {

// A shader embedded at build time (cmake/shaders.cmake): `name` is what
// pipelines ask for ("terrain_clouds.frag"), compiled from glsl/`source`
// ("terrain.frag") with `defines` ("SHAFTS_TERRAIN_CLOUDS=1", NAME=VALUE
// separated by spaces; the viewer's hot reload compiles with them again).
struct EmbeddedShader {
  const char* name;
  const char* source;
  const char* defines;
  const uint32_t* code;
  size_t words;
};
// Every embedded shader: the program's, then those added by
// add_embedded_shaders.
std::vector<EmbeddedShader> embedded_shaders();
// Adds a table that shader_code also searches: the test executables' registry
// of test_* shaders (which the program does not ship) adds itself when loaded.
void add_embedded_shaders(std::span<const EmbeddedShader> shaders);
// The SPIR-V embedded for `name`, e.g. "sky.frag". Throws when there is none.
std::span<const uint32_t> shader_code(const char* name);
// What pipeline creation uses: $SHAFTS_SHADER_DIR/NAME.spv when that
// environment variable is set and the file exists (hot reload: recreate the
// pipeline to pick up a new file), else the embedded code. Throws on a file
// that is not SPIR-V.
std::vector<uint32_t> load_shader_code(const char* name);

struct Binding {
  uint32_t binding = 0;
  VkDescriptorType type = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  VkShaderStageFlags stages = 0;
};

struct Pipeline {
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;  // set 0, PUSH_DESCRIPTOR_BIT_KHR
  VkPipelineBindPoint bind_point = VK_PIPELINE_BIND_POINT_COMPUTE;
  uint32_t push_constant_size = 0;  // bytes; stages: COMPUTE, or VERTEX | FRAGMENT
  VkShaderStageFlags push_constant_stages = 0;
  std::vector<Binding> bindings;  // DescriptorWriter::push checks its writes against these
  std::string name;
};

Pipeline create_compute_pipeline(Device& device, const char* name, const char* shader,
                                 std::vector<Binding> bindings, uint32_t push_constant_size);

// Blend equations, the same for colour and alpha (src = fragment output):
enum class Blend {
  None,
  Additive,           // dst = dst + src
  PremultipliedOver,  // dst = src + (1 - src.a) dst    (back-to-front, premultiplied)
  Under,              // dst = dst + (1 - dst.a) src    (front-to-back)
  ReverseSubtract,    // dst = dst - src
  Multiply,           // dst = dst * src
};

// One specialization constant: the shader's `layout(constant_id = id) const
// uint NAME = default;` takes `value` when the pipeline is made. A shader
// variant without a second copy of the source, and unlike a uniform the
// compiler sees the value: a branch on it is folded away (lavapipe otherwise
// runs both sides of a branch on a uniform, per fragment).
struct SpecializationConstant {
  uint32_t constant_id = 0;
  uint32_t value = 0;
};

struct GraphicsPipelineDesc {
  std::string name;
  const char* vertex_shader = nullptr;
  const char* fragment_shader = nullptr;
  // Applied to both stages; an id a stage does not declare is ignored there
  // (Vulkan's rule), one listed twice is refused.
  std::vector<SpecializationConstant> specialization;
  std::vector<Binding> bindings;
  uint32_t push_constant_size = 0;
  std::vector<VkFormat> color_formats;
  VkFormat depth_format = VK_FORMAT_UNDEFINED;
  Blend blend = Blend::None;  // applied to every colour attachment
  bool depth_test = false, depth_write = false;
  VkCompareOp depth_compare = VK_COMPARE_OP_LESS_OR_EQUAL;
  // Stencil, for a depth_format with a stencil aspect; one state for both
  // faces. stencil_pass is taken where both tests pass (the reference, or the
  // shader's exported value, for REPLACE); a dynamic reference is set per draw
  // with vkCmdSetStencilReference.
  bool stencil_test = false;
  VkCompareOp stencil_compare = VK_COMPARE_OP_ALWAYS;
  VkStencilOp stencil_pass = VK_STENCIL_OP_KEEP;
  uint32_t stencil_write_mask = 0;
  bool dynamic_stencil_reference = false;
  VkCullModeFlags cull = VK_CULL_MODE_NONE;  // front faces are counter-clockwise
  bool depth_clamp = false;  // ignored when the device lacks depthClamp (Device::depth_clamp)
  bool depth_bias = false;
  float depth_bias_constant = 0, depth_bias_slope = 0;
  // Vertex input. vertex_stride 0: no vertex buffer (e.g. a full-screen
  // triangle from gl_VertexIndex); else one buffer at binding 0, per vertex.
  uint32_t vertex_stride = 0;
  std::vector<VkVertexInputAttributeDescription> vertex_attributes;
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
};

// Viewport and scissor are dynamic state. The pipeline is created against a
// render pass built from the formats alone (any render pass with the same
// formats is compatible, whatever its load ops and layouts).
Pipeline create_graphics_pipeline(Device& device, const GraphicsPipelineDesc& desc);
void destroy_pipeline(Device& device, Pipeline& pipeline);

// RenderPassAttachment {format, load, layout, store} is declared in
// engine/vk/device.h. Store ops are STORE, or NONE for read-only attachments.
// Cached in the Device by value; lives until destroy_device.
VkRenderPass get_render_pass(Device& device, const std::vector<RenderPassAttachment>& colors,
                             std::optional<RenderPassAttachment> depth);
// Views in attachment order (colours, then depth). Cached by (render pass,
// views, size); destroy_image drops the entries of its views
// (invalidate_framebuffers, engine/vk/device.h).
VkFramebuffer get_framebuffer(Device& device, VkRenderPass pass,
                              const std::vector<VkImageView>& views, uint32_t width,
                              uint32_t height);

// Collects push-descriptor writes for set 0:
//   DescriptorWriter().uniform(0, frame_ubo).sampled(1, lut.view, layout, d.linear_clamp)
//       .storage(2, out.view).push(d, cmd, pipeline);
// push() throws when a write does not match the pipeline's bindings (wrong
// type or unknown binding) or a binding is left unwritten.
struct DescriptorWriter {
  struct Entry {
    uint32_t binding;
    VkDescriptorType type;
    VkDescriptorImageInfo image;
    VkDescriptorBufferInfo buffer;
  };
  std::vector<Entry> entries;

  DescriptorWriter& uniform(uint32_t binding, const Buffer& buffer);
  DescriptorWriter& uniform(uint32_t binding, VkBuffer buffer, VkDeviceSize offset,
                            VkDeviceSize range);
  DescriptorWriter& sampled(uint32_t binding, VkImageView view, VkImageLayout layout,
                            VkSampler sampler);
  DescriptorWriter& storage(uint32_t binding, VkImageView view);  // layout GENERAL
  DescriptorWriter& storage_buffer(uint32_t binding, const Buffer& buffer);
  void push(const Device& device, VkCommandBuffer cmd, const Pipeline& pipeline) const;
};

}  // namespace shafts
