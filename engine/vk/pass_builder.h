// Declaring a pass with each binding stated once. A pass names its inputs
// and outputs in the order of its shader's set-0 bindings; that one list gives
// the graph its reads and writes, the pipeline its descriptor set layout and
// the recording its push-descriptor writes, so the three cannot disagree:
//
//   PassBuilder b(g, "sky", PassType::Graphics);
//   b.uniforms(VK_SHADER_STAGE_FRAGMENT_BIT)                     // binding 0
//       .sampled(gsun_table, Access::SampledFragment, Sampler::Linear);  // binding 1
//   ImageHandle out = b.attach(hdr, Access::ColorAttachmentWrite);
//   b.record([](PassContext& ctx, const PassBindings& bind) {
//     const Pipeline& pipe = ctx.pipeline("sky", ...);  // with bind.layout()
//     bind.push(ctx, pipe);
//     vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
//   });
//
// A compute pass has the same in one chain: ComputePass, below.
// Attachments and depth-test reads are declared too (attach, attach_read) but
// take no binding. Compute shaders use local_size SHAFTS_LOCAL_SIZE^2
// (glsl/shared_types.h); dispatch_threads divides by it.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/vk/pipelines.h"
#include "engine/vk/record.h"
#include "glsl/shared_types.h"

namespace shafts {

// The samplers a sampled binding can use (Device::linear_clamp, nearest_clamp,
// shadow_compare, shadow_compare_nearest).
enum class Sampler : uint8_t { Linear, Nearest, ShadowCompare, ShadowCompareNearest };

// One set-0 binding, at the position it was declared.
struct PassBinding {
  enum class Kind : uint8_t { Uniforms, Sampled, Storage };
  Kind kind = Kind::Uniforms;
  ImageHandle image;  // Sampled, Storage: the version the pass uses
  Sampler sampler = Sampler::Linear;
  VkShaderStageFlags stages = 0;
};

// A pass's bindings, as its record function sees them.
struct PassBindings {
  std::vector<PassBinding> list;
  // The descriptor set layout's bindings (binding i = list[i]).
  std::vector<Binding> layout() const;
  // Binds `pipe` and pushes every binding's descriptor.
  void push(PassContext& ctx, const Pipeline& pipe) const;
};

class PassBuilder {
 public:
  PassBuilder(Graph& g, std::string name, PassType type);

  // Bindings, numbered in the order they are declared.
  // The frame's uniforms (gpu::FrameUniforms); stages: COMPUTE for a compute
  // pass unless given.
  PassBuilder& uniforms(VkShaderStageFlags stages = 0);
  // A sampled read (Access::Sampled* / DepthSampled*).
  PassBuilder& sampled(ImageHandle h, Access access, Sampler sampler);
  // A storage image written (or read and written); returns the new version.
  [[nodiscard]] ImageHandle storage(ImageHandle h, Access access);

  // Without a binding: attachments written (returns the new version) and
  // attachments only read (a depth test).
  [[nodiscard]] ImageHandle attach(ImageHandle h, Access access, ClearValue clear = {},
                                   LoadOp load = LoadOp::Clear);
  PassBuilder& attach_read(ImageHandle h, Access access);
  // An imported buffer the pass reads without a binding (vertex or index
  // input); PassContext::buffer gives it to the record function.
  PassBuilder& read(BufferHandle b, Access access);

  // The record function gets the bindings declared by then.
  void record(std::function<void(PassContext&, const PassBindings&)> fn);

 private:
  Graph& g_;
  PassId id_;
  PassType type_;
  PassBindings bindings_;
};

// A compute pass declared, bound and dispatched in one chain (kajiya's
// SimpleRenderPass): its bindings in the shader's order, its push constants,
// then what it dispatches over. The pipeline is the shader's, made on first
// use with the bindings' layout and the push constants' size.
//
//   ImageHandle out = ldr;
//   ComputePass(g, "output", "output.comp")
//       .uniforms()
//       .sampled(hdr, Access::SampledCompute, Sampler::Nearest)
//       .storage(out, Access::StorageWriteCompute)  // `out` is now the version written
//       .dispatch_over(out);
class ComputePass {
 public:
  ComputePass(Graph& g, std::string name, const char* shader);

  ComputePass& uniforms();
  ComputePass& sampled(ImageHandle h, Access access, Sampler sampler);
  // A storage image written (or read and written); `h` becomes the version
  // the pass writes.
  ComputePass& storage(ImageHandle& h, Access access);
  // The push constants, as the shader's push-constant block reads them.
  template <class Push>
  ComputePass& push(const Push& p) {
    const auto* bytes = reinterpret_cast<const uint8_t*>(&p);
    push_.assign(bytes, bytes + sizeof(Push));
    return *this;
  }

  // One thread per texel of `image` (its extent when the pass runs).
  void dispatch_over(ImageHandle image);
  // width x height x depth threads.
  void dispatch(uint32_t width, uint32_t height, uint32_t depth = 1);
  // Workgroups, for a shader whose local size is not kLocalSize^2.
  void dispatch_groups(uint32_t x, uint32_t y = 1, uint32_t z = 1);

 private:
  void record(std::function<void(PassContext&)> dispatch);

  PassBuilder builder_;
  const char* shader_;
  std::vector<uint8_t> push_;
};

// The workgroup size of every compute shader (SHAFTS_LOCAL_SIZE x SHAFTS_LOCAL_SIZE).
inline constexpr uint32_t kLocalSize = SHAFTS_LOCAL_SIZE;
// Dispatches enough workgroups to cover width x height x depth threads.
void dispatch_threads(PassContext& ctx, uint32_t width, uint32_t height, uint32_t depth = 1);
inline void dispatch_threads(PassContext& ctx, VkExtent3D threads) {
  dispatch_threads(ctx, threads.width, threads.height, threads.depth);
}

}  // namespace shafts
