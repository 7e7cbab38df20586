#include "passes/shafts_subtract.h"

#include <stdexcept>

#include "engine/vk/pass_builder.h"
#include "passes/shafts_blur.h"

namespace shafts {

ImageHandle shafts_subtract_inplace_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                         std::shared_ptr<const std::vector<SlicePolygon>> slices) {
  PassBuilder b(g, "shafts_subtract_inplace", PassType::Graphics);
  declare_slice_inputs(b, in);
  ImageHandle out = b.attach(hdr, Access::ColorAttachmentBlend);
  const bool clouds = in.cloud_attenuation.has_value();
  const VkFormat format = g.image(hdr).desc.format;
  const SliceVariant variant = in.variant;
  b.record([slices, clouds, format, variant, in](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe =
        slice_pipeline(ctx, bind, clouds ? "shafts_subtract_clouds.frag" : "shafts_subtract.frag",
                       format, Blend::ReverseSubtract, variant);
    draw_slices(ctx, pipe, bind, *slices, in);
  });
  return out;
}

ImageHandle shafts_shielded_sum_pass(Graph& g, const SliceInputs& in, const char* name,
                                     VkFormat accum_format, ImageExtent extent,
                                     std::shared_ptr<const std::vector<SlicePolygon>> slices) {
  const bool fp32 = accum_format == VK_FORMAT_R32G32B32A32_SFLOAT;
  if (!fp32 && accum_format != VK_FORMAT_R16G16B16A16_SFLOAT)
    throw std::logic_error("shafts_shielded_sum_pass: the shielded sum is RGBA16F or RGBA32F");
  ImageHandle accum = g.create_image({name, accum_format, extent});
  // What the image is made with: a format override (`--image-format`) may
  // replace accum_format, and the pipeline must match the attachment.
  const VkFormat format = g.image(accum).desc.format;
  PassBuilder b(g, fp32 ? "shafts_subtract32" : "shafts_subtract", PassType::Graphics);
  declare_slice_inputs(b, in);
  accum = b.attach(accum, Access::ColorAttachmentWrite);  // cleared to 0, then summed
  const bool clouds = in.cloud_attenuation.has_value();
  const SliceVariant variant = in.variant;
  b.record([slices, clouds, format, variant, in](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe =
        slice_pipeline(ctx, bind, clouds ? "shafts_subtract_clouds.frag" : "shafts_subtract.frag",
                       format, Blend::Additive, variant);
    draw_slices(ctx, pipe, bind, *slices, in);
  });
  return accum;
}

ShaftResult shafts_subtract_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                 ImageHandle stats, VkFormat accum_format,
                                 std::shared_ptr<const std::vector<SlicePolygon>> slices) {
  const bool fp32 = accum_format == VK_FORMAT_R32G32B32A32_SFLOAT;
  ImageHandle accum = shafts_shielded_sum_pass(g, in, fp32 ? "shafts_accum" : "shafts_shielded",
                                               accum_format, ImageExtent::relative(), slices);
  if (in.variant.interleaved)
    accum = shafts_blur_pass(g, accum, in.ray_end, in.cloud_view_moments,
                             fp32 ? "shafts_accum_blurred" : "shafts_shielded_blurred");

  ImageHandle out = hdr, st = stats;
  ComputePass(g, "shafts_resolve", "shafts_resolve.comp")
      .sampled(accum, Access::SampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageReadWriteCompute)
      .storage(st, Access::StorageWriteCompute)
      .dispatch_over(out);
  return {out, st};
}

}  // namespace shafts
