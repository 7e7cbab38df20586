#include "passes/raymarch.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "engine/vk/pass_builder.h"

namespace shafts {

ShaftResult shafts_raymarch_pass(Graph& g, const SliceInputs& in,
                                 std::optional<ImageHandle> cloud_density, ImageHandle hdr,
                                 ImageHandle stats, uint32_t steps) {
  // Loop iterations per invocation: steps / 4 + steps + steps * (steps / 8) / 8
  // with clouds, which must stay under lavapipe's 65535 (see raymarch.h).
  if (cloud_density && steps > kMaxCloudReferenceSteps)
    throw std::invalid_argument("raymarch: at most " + std::to_string(kMaxCloudReferenceSteps) +
                                " steps with clouds (got " + std::to_string(steps) + ")");
  PassBuilder b(g, "shafts_raymarch", PassType::Compute);
  b.uniforms()
      .sampled(in.gsun_table, Access::SampledCompute, Sampler::Linear)
      .sampled(in.shadow_map, Access::DepthSampledCompute, Sampler::ShadowCompare)
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest);
  ImageHandle out = b.storage(hdr, Access::StorageReadWriteCompute);
  ImageHandle st = b.storage(stats, Access::StorageWriteCompute);
  const bool clouds = cloud_density.has_value();
  if (clouds) b.sampled(*cloud_density, Access::SampledCompute, Sampler::Linear);
  using Push = gpu::RaymarchPush;  // glsl/shared_types.h, as the shader reads it
  const Push push{std::max(steps, 1u), std::max(steps / 8, 16u)};
  b.record([clouds, out, push](PassContext& ctx, const PassBindings& bind) {
    const char* name = clouds ? "shafts_raymarch_clouds" : "shafts_raymarch";
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      return create_compute_pipeline(d, name, clouds ? "raymarch_clouds.comp" : "raymarch.comp",
                                     bind.layout(), sizeof(Push));
    });
    bind.push(ctx, pipe);
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof(push), &push);
    dispatch_threads(ctx, ctx.image(out).extent);
  });
  return {out, st};
}

}  // namespace shafts
