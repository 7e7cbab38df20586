#include "passes/shafts_fullvolume.h"

#include "engine/vk/pass_builder.h"

namespace shafts {

ShaftResult shafts_fullvolume_pass(Graph& g, const SliceInputs& in, SkyDome dome, ImageHandle hdr,
                                   ImageHandle stats,
                                   std::shared_ptr<const std::vector<SlicePolygon>> slices) {
  ImageHandle accum =
      g.create_image({"shafts_accum", VK_FORMAT_R32G32B32A32_SFLOAT, ImageExtent::relative()});
  PassBuilder b(g, "shafts_fullvolume", PassType::Graphics);
  declare_slice_inputs(b, in);
  accum = b.attach(accum, Access::ColorAttachmentWrite);  // cleared to 0, then summed
  const bool clouds = in.cloud_attenuation.has_value();
  // The baseline always takes the real density (its shader has no density
  // constant), whatever FrameSpec::shaft_density says.
  SliceVariant variant = in.variant;
  variant.density = ShaftDensity::Local;
  b.record([slices, clouds, variant, in](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = slice_pipeline(
        ctx, bind, clouds ? "shafts_fullvolume_clouds.frag" : "shafts_fullvolume.frag",
        VK_FORMAT_R32G32B32A32_SFLOAT, Blend::Additive, variant);
    draw_slices(ctx, pipe, bind, *slices, in);
  });

  ImageHandle out = hdr, st = stats;
  ComputePass(g, "shafts_fullvolume_resolve", "shafts_fullvolume_resolve.comp")
      .uniforms()
      .sampled(in.scatter_volume.rayleigh, Access::SampledCompute, Sampler::Linear)
      .sampled(in.scatter_volume.mie, Access::SampledCompute, Sampler::Linear)
      .sampled(dome.rayleigh, Access::SampledCompute, Sampler::Linear)
      .sampled(dome.mie, Access::SampledCompute, Sampler::Linear)
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageReadWriteCompute)
      .sampled(accum, Access::SampledCompute, Sampler::Nearest)
      .storage(st, Access::StorageWriteCompute)
      .dispatch_over(out);
  return {out, st};
}

}  // namespace shafts
