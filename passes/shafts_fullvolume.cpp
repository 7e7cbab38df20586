#include "passes/shafts_fullvolume.h"

#include "engine/vk/record.h"

namespace shafts {

ShaftResult shafts_fullvolume_pass(Graph& g, const SliceInputs& in, SkyDome dome, ImageHandle hdr,
                                   ImageHandle stats,
                                   std::shared_ptr<const std::vector<SlicePolygon>> slices) {
  ImageHandle accum =
      g.create_image({"shafts_accum", VK_FORMAT_R32G32B32A32_SFLOAT, ImageExtent::relative()});
  PassId p = g.add_pass("shafts_fullvolume", PassType::Graphics);
  read_slice_inputs(g, p, in);
  accum = g.write(p, accum, Access::ColorAttachmentWrite);  // cleared to 0, then summed
  const bool clouds = in.cloud_attenuation.has_value();
  g.set_record(p, [in, slices, clouds](PassContext& ctx) {
    const Pipeline& pipe = slice_pipeline(ctx, "shafts_fullvolume", clouds,
                                          VK_FORMAT_R32G32B32A32_SFLOAT, Blend::Additive);
    draw_slices(ctx, pipe, in, *slices);
  });

  PassId r = g.add_pass("shafts_fullvolume_resolve", PassType::Compute);
  g.read(r, in.gsun_table, Access::SampledCompute);
  g.read(r, dome.rayleigh, Access::SampledCompute);
  g.read(r, dome.mie, Access::SampledCompute);
  g.read(r, in.ray_end, Access::SampledCompute);
  g.read(r, accum, Access::SampledCompute);
  ImageHandle out = g.write(r, hdr, Access::StorageReadWriteCompute);
  ImageHandle st = g.write(r, stats, Access::StorageWriteCompute);
  ImageHandle gsun = in.gsun_table, ray_end = in.ray_end;
  g.set_record(r, [gsun, dome, ray_end, accum, out, st](PassContext& ctx) {
    const Pipeline& pipe = ctx.pipeline("shafts_fullvolume_resolve", [](Device& d) {
      std::vector<Binding> b = {
          {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}};
      for (uint32_t i : {1u, 2u, 3u, 4u})
        b.push_back({i, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT});
      b.push_back({5, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT});
      b.push_back({6, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT});
      b.push_back({7, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT});
      return create_compute_pipeline(d, "shafts_fullvolume_resolve",
                                     "shafts_fullvolume_resolve.comp", b, 0);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe.pipeline);
    DescriptorWriter()
        .uniform(0, ctx.uniforms)
        .sampled(1, ctx.image(gsun).view, ctx.layout(gsun), ctx.device.linear_clamp)
        .sampled(2, ctx.image(dome.rayleigh).view, ctx.layout(dome.rayleigh),
                 ctx.device.linear_clamp)
        .sampled(3, ctx.image(dome.mie).view, ctx.layout(dome.mie), ctx.device.linear_clamp)
        .sampled(4, ctx.image(ray_end).view, ctx.layout(ray_end), ctx.device.nearest_clamp)
        .storage(5, ctx.image(out).view)
        .sampled(6, ctx.image(accum).view, ctx.layout(accum), ctx.device.nearest_clamp)
        .storage(7, ctx.image(st).view)
        .push(ctx.device, ctx.cmd, pipe);
    const VkExtent3D e = ctx.image(out).extent;
    vkCmdDispatch(ctx.cmd, (e.width + 7) / 8, (e.height + 7) / 8, 1);
  });
  return {out, st};
}

}  // namespace shafts
