#include "engine/vk/pass_builder.h"

#include <stdexcept>

namespace shafts {
namespace {

// The shader stages that an access's pipeline stages run.
VkShaderStageFlags shader_stages_of(Access access) {
  const VkPipelineStageFlags2 s = access_info(access).stages;
  VkShaderStageFlags out = 0;
  if (s & VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT) out |= VK_SHADER_STAGE_VERTEX_BIT;
  if (s & VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT) out |= VK_SHADER_STAGE_FRAGMENT_BIT;
  if (s & VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT) out |= VK_SHADER_STAGE_COMPUTE_BIT;
  return out;
}

VkSampler sampler_of(const Device& d, Sampler s) {
  switch (s) {
    case Sampler::Linear:
      return d.linear_clamp;
    case Sampler::Nearest:
      return d.nearest_clamp;
    case Sampler::ShadowCompare:
      return d.shadow_compare;
    case Sampler::ShadowCompareNearest:
      return d.shadow_compare_nearest;
  }
  return VK_NULL_HANDLE;
}

}  // namespace

std::vector<Binding> PassBindings::layout() const {
  std::vector<Binding> out;
  for (uint32_t i = 0; i < list.size(); ++i) {
    const PassBinding& b = list[i];
    const VkDescriptorType type =
        b.kind == PassBinding::Kind::Uniforms  ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER
        : b.kind == PassBinding::Kind::Sampled ? VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER
                                               : VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
    out.push_back({i, type, b.stages});
  }
  return out;
}

void PassBindings::push(PassContext& ctx, const Pipeline& pipe) const {
  vkCmdBindPipeline(ctx.cmd, pipe.bind_point, pipe.pipeline);
  if (list.empty()) return;
  DescriptorWriter w;
  for (uint32_t i = 0; i < list.size(); ++i) {
    const PassBinding& b = list[i];
    switch (b.kind) {
      case PassBinding::Kind::Uniforms:
        w.uniform(i, ctx.uniforms);
        break;
      case PassBinding::Kind::Sampled:
        w.sampled(i, ctx.image(b.image).view, ctx.layout(b.image),
                  sampler_of(ctx.device, b.sampler));
        break;
      case PassBinding::Kind::Storage:
        w.storage(i, ctx.image(b.image).view);
        break;
    }
  }
  w.push(ctx.device, ctx.cmd, pipe);
}

PassBuilder::PassBuilder(Graph& g, std::string name, PassType type)
    : g_(g), id_(g.add_pass(std::move(name), type)), type_(type) {}

PassBuilder& PassBuilder::uniforms(VkShaderStageFlags stages) {
  if (stages == 0) {
    if (type_ != PassType::Compute)
      throw std::logic_error("pass '" + g_.passes()[id_.index].name +
                             "': the uniforms of a graphics pass need their stages");
    stages = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  bindings_.list.push_back({PassBinding::Kind::Uniforms, {}, Sampler::Linear, stages});
  return *this;
}

PassBuilder& PassBuilder::sampled(ImageHandle h, Access access, Sampler sampler) {
  g_.read(id_, h, access);
  bindings_.list.push_back({PassBinding::Kind::Sampled, h, sampler, shader_stages_of(access)});
  return *this;
}

ImageHandle PassBuilder::storage(ImageHandle h, Access access) {
  const ImageHandle out = g_.write(id_, h, access);
  bindings_.list.push_back(
      {PassBinding::Kind::Storage, out, Sampler::Linear, shader_stages_of(access)});
  return out;
}

ImageHandle PassBuilder::attach(ImageHandle h, Access access, ClearValue clear, LoadOp load) {
  return g_.write(id_, h, access, clear, load);
}

PassBuilder& PassBuilder::attach_read(ImageHandle h, Access access) {
  g_.read(id_, h, access);
  return *this;
}

PassBuilder& PassBuilder::read(BufferHandle b, Access access) {
  g_.read(id_, b, access);
  return *this;
}

void PassBuilder::record(std::function<void(PassContext&, const PassBindings&)> fn) {
  g_.set_record(
      id_, [fn = std::move(fn), bindings = bindings_](PassContext& ctx) { fn(ctx, bindings); });
}

ComputePass::ComputePass(Graph& g, std::string name, const char* shader)
    : builder_(g, std::move(name), PassType::Compute), shader_(shader) {}

ComputePass& ComputePass::uniforms() {
  builder_.uniforms();
  return *this;
}

ComputePass& ComputePass::sampled(ImageHandle h, Access access, Sampler sampler) {
  builder_.sampled(h, access, sampler);
  return *this;
}

ComputePass& ComputePass::storage(ImageHandle& h, Access access) {
  h = builder_.storage(h, access);
  return *this;
}

void ComputePass::dispatch_over(ImageHandle image) {
  record([image](PassContext& ctx) { dispatch_threads(ctx, ctx.image(image).extent); });
}

void ComputePass::dispatch(uint32_t width, uint32_t height, uint32_t depth) {
  record([=](PassContext& ctx) { dispatch_threads(ctx, width, height, depth); });
}

void ComputePass::dispatch_groups(uint32_t x, uint32_t y, uint32_t z) {
  record([=](PassContext& ctx) { vkCmdDispatch(ctx.cmd, x, y, z); });
}

void ComputePass::record(std::function<void(PassContext&)> dispatch) {
  builder_.record([shader = shader_, push = push_, dispatch = std::move(dispatch)](
                      PassContext& ctx, const PassBindings& bind) {
    // Cached by the shader's name: its bindings and push constants are the
    // shader's own, the same in every pass that runs it.
    const Pipeline& pipe = ctx.pipeline(shader, [&](Device& d) {
      return create_compute_pipeline(d, shader, shader, bind.layout(), uint32_t(push.size()));
    });
    bind.push(ctx, pipe);
    if (!push.empty())
      vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, uint32_t(push.size()),
                         push.data());
    dispatch(ctx);
  });
}

void dispatch_threads(PassContext& ctx, uint32_t width, uint32_t height, uint32_t depth) {
  auto groups = [](uint32_t n) { return (n + kLocalSize - 1) / kLocalSize; };
  // 2D workgroups (kLocalSize^2 threads); the third dimension one thread deep.
  vkCmdDispatch(ctx.cmd, groups(width), groups(height), depth);
}

}  // namespace shafts
