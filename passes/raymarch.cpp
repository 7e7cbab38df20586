#include "passes/raymarch.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "engine/vk/record.h"

namespace shafts {

ShaftResult shafts_raymarch_pass(Graph& g, const SliceInputs& in,
                                 std::optional<ImageHandle> cloud_density, ImageHandle hdr,
                                 ImageHandle stats, uint32_t steps) {
  // Loop iterations per invocation: steps / 4 + steps + steps * (steps / 8) / 8
  // with clouds, which must stay under lavapipe's 65535 (see raymarch.h).
  if (cloud_density && steps > kMaxCloudReferenceSteps)
    throw std::invalid_argument("raymarch: at most " + std::to_string(kMaxCloudReferenceSteps) +
                                " steps with clouds (got " + std::to_string(steps) + ")");
  PassId p = g.add_pass("shafts_raymarch", PassType::Compute);
  g.read(p, in.gsun_table, Access::SampledCompute);
  g.read(p, in.shadow_map, Access::DepthSampledCompute);
  g.read(p, in.ray_end, Access::SampledCompute);
  if (cloud_density) g.read(p, *cloud_density, Access::SampledCompute);
  ImageHandle out = g.write(p, hdr, Access::StorageReadWriteCompute);
  ImageHandle st = g.write(p, stats, Access::StorageWriteCompute);
  using Push = gpu::RaymarchPush;  // glsl/shared_types.h, as the shader reads it
  const Push push{std::max(steps, 1u), std::max(steps / 8, 16u)};
  g.set_record(p, [in, cloud_density, out, st, push](PassContext& ctx) {
    const bool clouds = cloud_density.has_value();
    const char* name = clouds ? "shafts_raymarch_clouds" : "shafts_raymarch";
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      std::vector<Binding> b = {
          {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
          {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
          {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
          {3, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
          {4, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT},
          {5, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}};
      if (clouds)
        b.push_back({6, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT});
      return create_compute_pipeline(d, name, clouds ? "raymarch_clouds.comp" : "raymarch.comp", b,
                                     sizeof(Push));
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe.pipeline);
    DescriptorWriter w;
    w.uniform(0, ctx.uniforms)
        .sampled(1, ctx.image(in.gsun_table).view, ctx.layout(in.gsun_table),
                 ctx.device.linear_clamp)
        .sampled(2, ctx.image(in.shadow_map).view, ctx.layout(in.shadow_map),
                 ctx.device.shadow_compare)
        .sampled(3, ctx.image(in.ray_end).view, ctx.layout(in.ray_end), ctx.device.nearest_clamp)
        .storage(4, ctx.image(out).view)
        .storage(5, ctx.image(st).view);
    if (clouds)
      w.sampled(6, ctx.image(*cloud_density).view, ctx.layout(*cloud_density),
                ctx.device.linear_clamp);
    w.push(ctx.device, ctx.cmd, pipe);
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof(push), &push);
    const VkExtent3D e = ctx.image(out).extent;
    vkCmdDispatch(ctx.cmd, (e.width + 7) / 8, (e.height + 7) / 8, 1);
  });
  return {out, st};
}

}  // namespace shafts
