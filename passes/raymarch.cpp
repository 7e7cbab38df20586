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
  ImageHandle out = hdr, st = stats;
  ComputePass b(g, "shafts_raymarch", cloud_density ? "raymarch_clouds.comp" : "raymarch.comp");
  b.uniforms()
      .sampled(in.gsun_table, Access::SampledCompute, Sampler::Linear)
      .sampled(in.shadow_map, Access::DepthSampledCompute, Sampler::ShadowCompare)
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageReadWriteCompute)
      .storage(st, Access::StorageWriteCompute);
  if (cloud_density) b.sampled(*cloud_density, Access::SampledCompute, Sampler::Linear);
  // glsl/shared_types.h, as the shader reads it
  b.push(gpu::RaymarchPush{std::max(steps, 1u), std::max(steps / 8, 16u)}).dispatch_over(out);
  return {out, st};
}

}  // namespace shafts
