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

  PassBuilder e(g, "shafts_ray_end_reduce", PassType::Compute);
  e.sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest);
  ImageDesc end_desc = shaft_ray_end_desc();
  end_desc.name = "shafts_ray_end_reduced";
  end_desc.extent = reduced;
  ImageHandle end = e.storage(g.create_image(end_desc), Access::StorageWriteCompute);
  e.record([end](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("shafts_ray_end_reduce", [&](Device& d) {
      return create_compute_pipeline(d, "shafts_ray_end_reduce", "shafts_ray_end_reduce.comp",
                                     bind.layout(), 0);
    });
    bind.push(ctx, pipe);
    dispatch_threads(ctx, ctx.image(end).extent);
  });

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

  PassBuilder u(g, "shafts_upsample", PassType::Compute);
  u.sampled(accum, Access::SampledCompute, Sampler::Nearest)
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .sampled(end, Access::SampledCompute, Sampler::Nearest);
  ImageHandle out = u.storage(hdr, Access::StorageReadWriteCompute);
  ImageHandle st = u.storage(stats, Access::StorageWriteCompute);
  u.record([out](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("shafts_upsample", [&](Device& d) {
      return create_compute_pipeline(d, "shafts_upsample", "shafts_upsample.comp", bind.layout(),
                                     0);
    });
    bind.push(ctx, pipe);
    dispatch_threads(ctx, ctx.image(out).extent);
  });
  return {out, st};
}

}  // namespace shafts
