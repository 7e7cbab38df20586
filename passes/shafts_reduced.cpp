#include "passes/shafts_reduced.h"

#include <stdexcept>

#include "engine/vk/pass_builder.h"
#include "passes/shafts_subtract.h"

namespace shafts {

ShaftResult shafts_subtract_reduced_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                         ImageHandle stats, VkFormat accum_format, float scale,
                                         std::shared_ptr<const std::vector<SlicePolygon>> slices) {
  const bool fp32 = accum_format == VK_FORMAT_R32G32B32A32_SFLOAT;
  if (!fp32 && accum_format != VK_FORMAT_R16G16B16A16_SFLOAT)
    throw std::logic_error("shafts_subtract_reduced_pass: the shielded sum is RGBA16F or RGBA32F");
  if (!(scale > 0.f && scale < 1.f))
    throw std::logic_error("shafts_subtract_reduced_pass: the scale is in (0, 1)");
  const ImageExtent reduced = ImageExtent::relative(scale, scale);

  ImageDesc end_desc = shaft_ray_end_desc();
  end_desc.name = "shafts_ray_end_reduced";
  end_desc.extent = reduced;
  ImageHandle end = g.create_image(end_desc);
  ComputePass(g, "shafts_ray_end_reduce", "shafts_ray_end_reduce.comp")
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .storage(end, Access::StorageWriteCompute)
      .dispatch_over(end);

  // The slices as at full scale (the same pipeline: the fragment shader maps
  // its pixel to NDC by the ray-end image's size), into the reduced sum.
  SliceInputs rin = in;
  rin.ray_end = end;
  // Not depth-tested: the terrain's depth is the output's size, not the
  // reduced target's (the fragment shader still cuts each slab at the
  // reduced texel's farthest ray end).
  rin.depth.reset();
  rin.variant.depth_tested = false;
  ImageHandle accum =
      shafts_shielded_sum_pass(g, rin, fp32 ? "shafts_accum_reduced" : "shafts_shielded_reduced",
                               accum_format, reduced, slices);

  ImageHandle out = hdr, st = stats;
  ComputePass(g, "shafts_upsample", "shafts_upsample.comp")
      .sampled(accum, Access::SampledCompute, Sampler::Nearest)
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .sampled(end, Access::SampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageReadWriteCompute)
      .storage(st, Access::StorageWriteCompute)
      .dispatch_over(out);
  return {out, st};
}

}  // namespace shafts
