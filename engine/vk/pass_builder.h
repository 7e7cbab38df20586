// Declaring a pass with each binding stated once. A pass names its inputs
// and outputs in the order of its shader's set-0 bindings; that one list gives
// the graph its reads and writes, the pipeline its descriptor set layout and
// the recording its push-descriptor writes, so the three cannot disagree:
//
//   PassBuilder b(g, "output", PassType::Compute);
//   b.uniforms();                                         // binding 0
//   b.sampled(hdr, Access::SampledCompute, Sampler::Nearest);  // binding 1
//   ImageHandle out = b.storage(ldr, Access::StorageWriteCompute);  // binding 2
//   b.record([out](PassContext& ctx, const PassBindings& bind) {
//     const Pipeline& pipe = ctx.pipeline("output", [&](Device& d) {
//       return create_compute_pipeline(d, "output", "output.comp", bind.layout(), 0);
//     });
//     bind.push(ctx, pipe);
//     dispatch_threads(ctx, ctx.image(out).extent);
//   });
//
// Attachments and depth-test reads are declared too (attach, attach_read) but
// take no binding. Compute shaders use local_size SHAFTS_LOCAL_SIZE^2
// (glsl/shared_types.h); dispatch_threads divides by it.
#pragma once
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

  // The record function gets the bindings declared by then.
  void record(std::function<void(PassContext&, const PassBindings&)> fn);

 private:
  Graph& g_;
  PassId id_;
  PassType type_;
  PassBindings bindings_;
};

// The workgroup size of every compute shader (SHAFTS_LOCAL_SIZE x SHAFTS_LOCAL_SIZE).
inline constexpr uint32_t kLocalSize = SHAFTS_LOCAL_SIZE;
// Dispatches enough workgroups to cover width x height x depth threads.
void dispatch_threads(PassContext& ctx, uint32_t width, uint32_t height, uint32_t depth = 1);
inline void dispatch_threads(PassContext& ctx, VkExtent3D threads) {
  dispatch_threads(ctx, threads.width, threads.height, threads.depth);
}

}  // namespace shafts
