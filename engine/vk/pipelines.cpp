#include "engine/vk/pipelines.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "engine/graph/access.h"
#include "engine/vk/vk_check.h"

namespace shafts {

// The program's shaders, in the generated shader_registry.cpp (cmake/shaders.cmake).
extern const std::span<const EmbeddedShader> kProgramShaders;

namespace {

constexpr uint32_t kSpirvMagic = 0x07230203;

VkShaderModule create_module(Device& d, const char* name) {
  std::vector<uint32_t> code = load_shader_code(name);
  VkShaderModuleCreateInfo info = {VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  info.codeSize = code.size() * sizeof(uint32_t);
  info.pCode = code.data();
  VkShaderModule module = VK_NULL_HANDLE;
  VK_CHECK(vkCreateShaderModule(d.device, &info, nullptr, &module));
  set_debug_name(d, module, name);
  return module;
}

// Set layout and pipeline layout shared by both pipeline kinds.
void create_layouts(Device& d, Pipeline& p, VkShaderStageFlags push_stages) {
  if (p.push_constant_size % 4 != 0 ||
      p.push_constant_size > d.properties.limits.maxPushConstantsSize)
    throw std::runtime_error("pipeline '" + p.name + "': push constant size " +
                             std::to_string(p.push_constant_size) +
                             " is not a multiple of 4 within maxPushConstantsSize " +
                             std::to_string(d.properties.limits.maxPushConstantsSize));
  std::vector<VkDescriptorSetLayoutBinding> bindings;
  for (const Binding& b : p.bindings) {
    for (const VkDescriptorSetLayoutBinding& other : bindings)
      if (other.binding == b.binding)
        throw std::runtime_error("pipeline '" + p.name + "': binding " + std::to_string(b.binding) +
                                 " declared twice");
    bindings.push_back({b.binding, b.type, 1, b.stages, nullptr});
  }
  VkDescriptorSetLayoutCreateInfo set_info = {VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  set_info.flags = VK_DESCRIPTOR_SET_LAYOUT_CREATE_PUSH_DESCRIPTOR_BIT_KHR;
  set_info.bindingCount = uint32_t(bindings.size());
  set_info.pBindings = bindings.data();
  VK_CHECK(vkCreateDescriptorSetLayout(d.device, &set_info, nullptr, &p.set_layout));
  set_debug_name(d, p.set_layout, (p.name + " set layout").c_str());

  p.push_constant_stages = p.push_constant_size ? push_stages : 0;
  VkPushConstantRange range = {push_stages, 0, p.push_constant_size};
  VkPipelineLayoutCreateInfo layout_info = {VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  layout_info.setLayoutCount = 1;
  layout_info.pSetLayouts = &p.set_layout;
  layout_info.pushConstantRangeCount = p.push_constant_size ? 1 : 0;
  layout_info.pPushConstantRanges = &range;
  VK_CHECK(vkCreatePipelineLayout(d.device, &layout_info, nullptr, &p.layout));
  set_debug_name(d, p.layout, (p.name + " layout").c_str());
}

VkPipelineColorBlendAttachmentState blend_state(Blend blend) {
  VkPipelineColorBlendAttachmentState s = {};
  s.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT |
                     VK_COLOR_COMPONENT_B_BIT | VK_COLOR_COMPONENT_A_BIT;
  auto set = [&](VkBlendFactor src, VkBlendFactor dst, VkBlendOp op, VkBlendFactor src_a,
                 VkBlendFactor dst_a) {
    s.blendEnable = VK_TRUE;
    s.srcColorBlendFactor = src;
    s.dstColorBlendFactor = dst;
    s.colorBlendOp = op;
    s.srcAlphaBlendFactor = src_a;
    s.dstAlphaBlendFactor = dst_a;
    s.alphaBlendOp = op;
  };
  switch (blend) {
    case Blend::None:
      break;
    case Blend::Additive:
      set(VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_ONE, VK_BLEND_OP_ADD, VK_BLEND_FACTOR_ONE,
          VK_BLEND_FACTOR_ONE);
      break;
    case Blend::PremultipliedOver:
      set(VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA, VK_BLEND_OP_ADD,
          VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA);
      break;
    case Blend::Under:
      set(VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA, VK_BLEND_FACTOR_ONE, VK_BLEND_OP_ADD,
          VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA, VK_BLEND_FACTOR_ONE);
      break;
    case Blend::ReverseSubtract:  // REVERSE_SUBTRACT is dst * dstFactor - src * srcFactor
      set(VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_ONE, VK_BLEND_OP_REVERSE_SUBTRACT,
          VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_ONE);
      break;
    case Blend::Multiply:
      set(VK_BLEND_FACTOR_ZERO, VK_BLEND_FACTOR_SRC_COLOR, VK_BLEND_OP_ADD, VK_BLEND_FACTOR_ZERO,
          VK_BLEND_FACTOR_SRC_ALPHA);
      break;
  }
  return s;
}

std::string formats_text(const std::vector<RenderPassAttachment>& colors,
                         const std::optional<RenderPassAttachment>& depth) {
  std::string out;
  for (const auto& c : colors) out += (out.empty() ? "" : ",") + std::string(format_name(c.format));
  if (depth) out += (out.empty() ? "" : ",") + std::string(format_name(depth->format));
  return out;
}

}  // namespace

namespace {
std::vector<std::span<const EmbeddedShader>>& added_shaders() {
  static std::vector<std::span<const EmbeddedShader>> tables;
  return tables;
}
}  // namespace

void add_embedded_shaders(std::span<const EmbeddedShader> shaders) {
  added_shaders().push_back(shaders);
}

std::vector<EmbeddedShader> embedded_shaders() {
  std::vector<EmbeddedShader> out(kProgramShaders.begin(), kProgramShaders.end());
  for (std::span<const EmbeddedShader> table : added_shaders())
    out.insert(out.end(), table.begin(), table.end());
  return out;
}

std::span<const uint32_t> shader_code(const char* name) {
  for (const EmbeddedShader& s : embedded_shaders())
    if (std::strcmp(s.name, name) == 0) return {s.code, s.words};
  throw std::runtime_error(std::string("shader_code: no embedded shader \"") + name +
                           "\" (a glsl/ file or a variant in cmake/shader_variants.cmake)");
}

std::vector<uint32_t> load_shader_code(const char* name) {
  if (const char* dir = std::getenv("SHAFTS_SHADER_DIR"); dir && *dir) {
    std::filesystem::path path = std::filesystem::path(dir) / (std::string(name) + ".spv");
    std::ifstream file(path, std::ios::binary);
    if (file) {
      std::vector<char> bytes((std::istreambuf_iterator<char>(file)),
                              std::istreambuf_iterator<char>());
      std::vector<uint32_t> code(bytes.size() / 4);
      std::memcpy(code.data(), bytes.data(), code.size() * 4);
      if (bytes.size() % 4 != 0 || code.empty() || code[0] != kSpirvMagic)
        throw std::runtime_error("load_shader_code: " + path.string() + " is not SPIR-V");
      return code;
    }
  }
  std::span<const uint32_t> code = shader_code(name);
  return {code.begin(), code.end()};
}

Pipeline create_compute_pipeline(Device& d, const char* name, const char* shader,
                                 std::vector<Binding> bindings, uint32_t push_constant_size) {
  Pipeline p;
  p.name = name;
  p.bind_point = VK_PIPELINE_BIND_POINT_COMPUTE;
  p.push_constant_size = push_constant_size;
  p.bindings = std::move(bindings);
  VkShaderModule module = VK_NULL_HANDLE;
  try {
    create_layouts(d, p, VK_SHADER_STAGE_COMPUTE_BIT);
    module = create_module(d, shader);
    VkComputePipelineCreateInfo info = {VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = module;
    info.stage.pName = "main";
    info.layout = p.layout;
    VK_CHECK(vkCreateComputePipelines(d.device, VK_NULL_HANDLE, 1, &info, nullptr, &p.pipeline));
    set_debug_name(d, p.pipeline, p.name.c_str());
  } catch (...) {
    vkDestroyShaderModule(d.device, module, nullptr);
    destroy_pipeline(d, p);
    throw;
  }
  vkDestroyShaderModule(d.device, module, nullptr);
  return p;
}

Pipeline create_graphics_pipeline(Device& d, const GraphicsPipelineDesc& desc) {
  Pipeline p;
  p.name = desc.name;
  p.bind_point = VK_PIPELINE_BIND_POINT_GRAPHICS;
  p.push_constant_size = desc.push_constant_size;
  p.bindings = desc.bindings;
  if (!desc.vertex_shader)
    throw std::runtime_error("create_graphics_pipeline '" + desc.name + "': no vertex shader");

  // Any render pass with the same formats (and sample counts) is compatible.
  std::vector<RenderPassAttachment> colors;
  for (VkFormat f : desc.color_formats)
    colors.push_back(
        {f, VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL});
  std::optional<RenderPassAttachment> depth;
  if (desc.depth_format != VK_FORMAT_UNDEFINED)
    depth = RenderPassAttachment{desc.depth_format, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
                                 has_stencil_format(desc.depth_format)
                                     ? VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL
                                     : VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL};

  VkShaderModule vs = VK_NULL_HANDLE, fs = VK_NULL_HANDLE;
  try {
    VkRenderPass pass = get_render_pass(d, colors, depth);
    create_layouts(d, p, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT);
    vs = create_module(d, desc.vertex_shader);
    if (desc.fragment_shader) fs = create_module(d, desc.fragment_shader);

    VkPipelineShaderStageCreateInfo stages[2] = {};
    stages[0] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stages[0].stage = VK_SHADER_STAGE_VERTEX_BIT;
    stages[0].module = vs;
    stages[0].pName = "main";
    stages[1] = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    stages[1].stage = VK_SHADER_STAGE_FRAGMENT_BIT;
    stages[1].module = fs;
    stages[1].pName = "main";
    std::vector<VkSpecializationMapEntry> spec_entries;
    std::vector<uint32_t> spec_values;
    for (const SpecializationConstant& c : desc.specialization) {
      for (const VkSpecializationMapEntry& e : spec_entries)
        if (e.constantID == c.constant_id)
          throw std::runtime_error("create_graphics_pipeline '" + desc.name +
                                   "': specialization constant " + std::to_string(c.constant_id) +
                                   " given twice");
      spec_entries.push_back(
          {c.constant_id, uint32_t(spec_values.size() * sizeof(uint32_t)), sizeof(uint32_t)});
      spec_values.push_back(c.value);
    }
    VkSpecializationInfo spec = {};
    spec.mapEntryCount = uint32_t(spec_entries.size());
    spec.pMapEntries = spec_entries.data();
    spec.dataSize = spec_values.size() * sizeof(uint32_t);
    spec.pData = spec_values.data();
    if (!spec_entries.empty())
      stages[0].pSpecializationInfo = stages[1].pSpecializationInfo = &spec;

    VkVertexInputBindingDescription vertex_binding = {0, desc.vertex_stride,
                                                      VK_VERTEX_INPUT_RATE_VERTEX};
    VkPipelineVertexInputStateCreateInfo vertex = {
        VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    if (desc.vertex_stride) {
      vertex.vertexBindingDescriptionCount = 1;
      vertex.pVertexBindingDescriptions = &vertex_binding;
      vertex.vertexAttributeDescriptionCount = uint32_t(desc.vertex_attributes.size());
      vertex.pVertexAttributeDescriptions = desc.vertex_attributes.data();
    }

    VkPipelineInputAssemblyStateCreateInfo assembly = {
        VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = desc.topology;

    VkPipelineViewportStateCreateInfo viewport = {
        VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;

    VkPipelineRasterizationStateCreateInfo raster = {
        VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.depthClampEnable = desc.depth_clamp && d.depth_clamp;
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = desc.cull;
    raster.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
    raster.depthBiasEnable = desc.depth_bias;
    raster.depthBiasConstantFactor = desc.depth_bias_constant;
    raster.depthBiasSlopeFactor = desc.depth_bias_slope;
    raster.lineWidth = 1.f;

    VkPipelineMultisampleStateCreateInfo multisample = {
        VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;

    VkPipelineDepthStencilStateCreateInfo depth_state = {
        VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depth_state.depthTestEnable = desc.depth_test;
    depth_state.depthWriteEnable = desc.depth_write;
    depth_state.depthCompareOp = desc.depth_compare;
    depth_state.stencilTestEnable = desc.stencil_test;
    VkStencilOpState face{};
    face.failOp = VK_STENCIL_OP_KEEP;
    face.passOp = desc.stencil_pass;
    face.depthFailOp = VK_STENCIL_OP_KEEP;
    face.compareOp = desc.stencil_compare;
    face.compareMask = 0xff;
    face.writeMask = desc.stencil_write_mask;
    depth_state.front = depth_state.back = face;

    std::vector<VkPipelineColorBlendAttachmentState> attachments(desc.color_formats.size(),
                                                                 blend_state(desc.blend));
    VkPipelineColorBlendStateCreateInfo blend = {
        VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blend.attachmentCount = uint32_t(attachments.size());
    blend.pAttachments = attachments.data();

    VkDynamicState dynamic_states[] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR,
                                       VK_DYNAMIC_STATE_STENCIL_REFERENCE};
    VkPipelineDynamicStateCreateInfo dynamic = {
        VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = desc.dynamic_stencil_reference ? 3 : 2;
    dynamic.pDynamicStates = dynamic_states;

    VkGraphicsPipelineCreateInfo info = {VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO};
    info.stageCount = fs ? 2 : 1;  // depth-only passes (shadow map) may have no fragment shader
    info.pStages = stages;
    info.pVertexInputState = &vertex;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pDepthStencilState = &depth_state;
    info.pColorBlendState = &blend;
    info.pDynamicState = &dynamic;
    info.layout = p.layout;
    info.renderPass = pass;
    info.subpass = 0;
    VK_CHECK(vkCreateGraphicsPipelines(d.device, VK_NULL_HANDLE, 1, &info, nullptr, &p.pipeline));
    set_debug_name(d, p.pipeline, p.name.c_str());
  } catch (...) {
    vkDestroyShaderModule(d.device, vs, nullptr);
    vkDestroyShaderModule(d.device, fs, nullptr);
    destroy_pipeline(d, p);
    throw;
  }
  vkDestroyShaderModule(d.device, vs, nullptr);
  vkDestroyShaderModule(d.device, fs, nullptr);
  return p;
}

void destroy_pipeline(Device& d, Pipeline& p) {
  vkDestroyPipeline(d.device, p.pipeline, nullptr);
  vkDestroyPipelineLayout(d.device, p.layout, nullptr);
  vkDestroyDescriptorSetLayout(d.device, p.set_layout, nullptr);
  p = Pipeline{};
}

VkRenderPass get_render_pass(Device& d, const std::vector<RenderPassAttachment>& colors,
                             std::optional<RenderPassAttachment> depth) {
  for (const CachedRenderPass& c : d.render_passes)
    if (c.colors == colors && c.depth == depth) return c.pass;

  std::vector<VkAttachmentDescription2> attachments;
  std::vector<VkAttachmentReference2> color_refs;
  auto add = [&](const RenderPassAttachment& a) {
    VkAttachmentDescription2 desc = {VK_STRUCTURE_TYPE_ATTACHMENT_DESCRIPTION_2};
    desc.format = a.format;
    desc.samples = VK_SAMPLE_COUNT_1_BIT;
    desc.loadOp = a.load;
    desc.storeOp = a.store;
    // A depth-stencil image keeps its stencil like its depth (the shaft
    // slices' cull mask, passes/shafts_cull.h).
    const bool stencil = has_stencil_format(a.format);
    desc.stencilLoadOp = stencil ? a.load : VK_ATTACHMENT_LOAD_OP_DONT_CARE;
    desc.stencilStoreOp = stencil ? a.store : VK_ATTACHMENT_STORE_OP_DONT_CARE;
    // Same layout in, during and out: no implicit layout transitions.
    desc.initialLayout = a.layout;
    desc.finalLayout = a.layout;
    attachments.push_back(desc);
    VkAttachmentReference2 ref = {VK_STRUCTURE_TYPE_ATTACHMENT_REFERENCE_2};
    ref.attachment = uint32_t(attachments.size() - 1);
    ref.layout = a.layout;
    return ref;
  };
  for (const RenderPassAttachment& c : colors) color_refs.push_back(add(c));
  VkAttachmentReference2 depth_ref = {VK_STRUCTURE_TYPE_ATTACHMENT_REFERENCE_2};
  if (depth) depth_ref = add(*depth);

  VkSubpassDescription2 subpass = {VK_STRUCTURE_TYPE_SUBPASS_DESCRIPTION_2};
  subpass.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  subpass.colorAttachmentCount = uint32_t(color_refs.size());
  subpass.pColorAttachments = color_refs.data();
  subpass.pDepthStencilAttachment = depth ? &depth_ref : nullptr;

  // Explicit external dependencies with empty masks (allowed with
  // synchronization2): they replace the implicit ones, so the render pass
  // itself orders nothing. The render graph's barriers before
  // vkCmdBeginRenderPass and after vkCmdEndRenderPass are the only
  // synchronization, and synchronization validation sees a missing one.
  VkSubpassDependency2 dependencies[2] = {};
  dependencies[0] = {VK_STRUCTURE_TYPE_SUBPASS_DEPENDENCY_2};
  dependencies[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  dependencies[0].dstSubpass = 0;
  dependencies[1] = {VK_STRUCTURE_TYPE_SUBPASS_DEPENDENCY_2};
  dependencies[1].srcSubpass = 0;
  dependencies[1].dstSubpass = VK_SUBPASS_EXTERNAL;

  VkRenderPassCreateInfo2 info = {VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO_2};
  info.attachmentCount = uint32_t(attachments.size());
  info.pAttachments = attachments.data();
  info.subpassCount = 1;
  info.pSubpasses = &subpass;
  info.dependencyCount = 2;
  info.pDependencies = dependencies;
  VkRenderPass pass = VK_NULL_HANDLE;
  VK_CHECK(vkCreateRenderPass2(d.device, &info, nullptr, &pass));
  set_debug_name(d, pass, ("render pass " + formats_text(colors, depth)).c_str());
  d.render_passes.push_back({colors, depth, pass});
  return pass;
}

VkFramebuffer get_framebuffer(Device& d, VkRenderPass pass, const std::vector<VkImageView>& views,
                              uint32_t width, uint32_t height) {
  for (const CachedFramebuffer& f : d.framebuffers)
    if (f.pass == pass && f.views == views && f.width == width && f.height == height)
      return f.framebuffer;
  VkFramebufferCreateInfo info = {VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  info.renderPass = pass;
  info.attachmentCount = uint32_t(views.size());
  info.pAttachments = views.data();
  info.width = width;
  info.height = height;
  info.layers = 1;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  VK_CHECK(vkCreateFramebuffer(d.device, &info, nullptr, &framebuffer));
  set_debug_name(d, framebuffer,
                 ("framebuffer " + std::to_string(width) + "x" + std::to_string(height)).c_str());
  d.framebuffers.push_back({pass, views, width, height, framebuffer});
  return framebuffer;
}

DescriptorWriter& DescriptorWriter::uniform(uint32_t binding, const Buffer& buffer) {
  return uniform(binding, buffer.buffer, 0, VK_WHOLE_SIZE);
}

DescriptorWriter& DescriptorWriter::uniform(uint32_t binding, VkBuffer buffer, VkDeviceSize offset,
                                            VkDeviceSize range) {
  entries.push_back({binding, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, {}, {buffer, offset, range}});
  return *this;
}

DescriptorWriter& DescriptorWriter::sampled(uint32_t binding, VkImageView view,
                                            VkImageLayout layout, VkSampler sampler) {
  entries.push_back(
      {binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, {sampler, view, layout}, {}});
  return *this;
}

DescriptorWriter& DescriptorWriter::storage(uint32_t binding, VkImageView view) {
  entries.push_back({binding,
                     VK_DESCRIPTOR_TYPE_STORAGE_IMAGE,
                     {VK_NULL_HANDLE, view, VK_IMAGE_LAYOUT_GENERAL},
                     {}});
  return *this;
}

DescriptorWriter& DescriptorWriter::storage_buffer(uint32_t binding, const Buffer& buffer) {
  entries.push_back(
      {binding, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, {}, {buffer.buffer, 0, VK_WHOLE_SIZE}});
  return *this;
}

void DescriptorWriter::push(const Device& d, VkCommandBuffer cmd, const Pipeline& p) const {
  std::vector<VkWriteDescriptorSet> writes;
  for (const Entry& e : entries) {
    auto b = std::find_if(p.bindings.begin(), p.bindings.end(),
                          [&](const Binding& x) { return x.binding == e.binding; });
    if (b == p.bindings.end())
      throw std::runtime_error("DescriptorWriter: pipeline '" + p.name + "' has no binding " +
                               std::to_string(e.binding));
    if (b->type != e.type)
      throw std::runtime_error("DescriptorWriter: pipeline '" + p.name + "' binding " +
                               std::to_string(e.binding) + " has another descriptor type");
    VkWriteDescriptorSet w = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    w.dstBinding = e.binding;
    w.descriptorCount = 1;
    w.descriptorType = e.type;
    if (e.type == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER || e.type == VK_DESCRIPTOR_TYPE_STORAGE_BUFFER)
      w.pBufferInfo = &e.buffer;
    else
      w.pImageInfo = &e.image;
    writes.push_back(w);
  }
  for (const Binding& b : p.bindings)
    if (std::none_of(entries.begin(), entries.end(),
                     [&](const Entry& e) { return e.binding == b.binding; }))
      throw std::runtime_error("DescriptorWriter: pipeline '" + p.name + "' binding " +
                               std::to_string(b.binding) + " not written");
  if (writes.empty()) return;  // vkCmdPushDescriptorSetKHR needs at least one write
  d.vkCmdPushDescriptorSetKHR(cmd, p.bind_point, p.layout, 0, uint32_t(writes.size()),
                              writes.data());
}

}  // namespace shafts
