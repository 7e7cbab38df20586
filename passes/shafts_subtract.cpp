#include "passes/shafts_subtract.h"

#include <stdexcept>

#include "engine/vk/record.h"

namespace shafts {

ImageHandle shafts_subtract_inplace_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                         std::shared_ptr<const std::vector<SlicePolygon>> slices) {
  PassId p = g.add_pass("shafts_subtract_inplace", PassType::Graphics);
  read_slice_inputs(g, p, in);
  ImageHandle out = g.write(p, hdr, Access::ColorAttachmentBlend);
  const bool clouds = in.cloud_attenuation.has_value();
  const VkFormat format = g.image(hdr).desc.format;
  g.set_record(p, [in, slices, clouds, format](PassContext& ctx) {
    const Pipeline& pipe =
        slice_pipeline(ctx, "shafts_subtract", clouds, format, Blend::ReverseSubtract);
    draw_slices(ctx, pipe, in, *slices);
  });
  return out;
}

ShaftResult shafts_subtract_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                 ImageHandle stats, VkFormat accum_format,
                                 std::shared_ptr<const std::vector<SlicePolygon>> slices) {
  const bool fp32 = accum_format == VK_FORMAT_R32G32B32A32_SFLOAT;
  if (!fp32 && accum_format != VK_FORMAT_R16G16B16A16_SFLOAT)
    throw std::logic_error("shafts_subtract_pass: the shielded sum is RGBA16F or RGBA32F");
  ImageHandle accum = g.create_image(
      {fp32 ? "shafts_accum" : "shafts_shielded", accum_format, ImageExtent::relative()});
  PassId p = g.add_pass(fp32 ? "shafts_subtract32" : "shafts_subtract", PassType::Graphics);
  read_slice_inputs(g, p, in);
  accum = g.write(p, accum, Access::ColorAttachmentWrite);  // cleared to 0, then summed
  const bool clouds = in.cloud_attenuation.has_value();
  g.set_record(p, [in, slices, clouds, accum_format](PassContext& ctx) {
    const Pipeline& pipe =
        slice_pipeline(ctx, "shafts_subtract", clouds, accum_format, Blend::Additive);
    draw_slices(ctx, pipe, in, *slices);
  });

  PassId r = g.add_pass("shafts_resolve", PassType::Compute);
  g.read(r, accum, Access::SampledCompute);
  ImageHandle out = g.write(r, hdr, Access::StorageReadWriteCompute);
  ImageHandle st = g.write(r, stats, Access::StorageWriteCompute);
  g.set_record(r, [accum, out, st](PassContext& ctx) {
    const Pipeline& pipe = ctx.pipeline("shafts_resolve", [](Device& d) {
      return create_compute_pipeline(
          d, "shafts_resolve", "shafts_resolve.comp",
          {{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
           {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT},
           {2, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}},
          0);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe.pipeline);
    DescriptorWriter()
        .sampled(0, ctx.image(accum).view, ctx.layout(accum), ctx.device.nearest_clamp)
        .storage(1, ctx.image(out).view)
        .storage(2, ctx.image(st).view)
        .push(ctx.device, ctx.cmd, pipe);
    const VkExtent3D e = ctx.image(out).extent;
    vkCmdDispatch(ctx.cmd, (e.width + 7) / 8, (e.height + 7) / 8, 1);
  });
  return {out, st};
}

}  // namespace shafts
