#include "passes/output.h"

#include "engine/vk/pass_builder.h"

namespace shafts {

ImageHandle output_pass(Graph& g, ImageHandle hdr, ImageHandle ldr) {
  PassBuilder b(g, "output", PassType::Compute);
  b.uniforms().sampled(hdr, Access::SampledCompute, Sampler::Nearest);
  ImageHandle out = b.storage(ldr, Access::StorageWriteCompute);
  b.record([out](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("output", [&](Device& d) {
      return create_compute_pipeline(d, "output", "output.comp", bind.layout(), 0);
    });
    bind.push(ctx, pipe);
    dispatch_threads(ctx, ctx.image(out).extent);
  });
  return out;
}

}  // namespace shafts
