#include "passes/output.h"

#include "engine/vk/record.h"

namespace shafts {

ImageHandle output_pass(Graph& g, ImageHandle hdr, ImageHandle ldr) {
  PassId p = g.add_pass("output", PassType::Compute);
  g.read(p, hdr, Access::SampledCompute);
  ImageHandle out = g.write(p, ldr, Access::StorageWriteCompute);
  g.set_record(p, [hdr, out](PassContext& ctx) {
    const Pipeline& pipe = ctx.pipeline("output", [](Device& d) {
      return create_compute_pipeline(
          d, "output", "output.comp",
          {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
           {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
           {2, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}},
          0);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe.pipeline);
    const Image& ldr_image = ctx.image(out);
    DescriptorWriter()
        .uniform(0, ctx.uniforms)
        .sampled(1, ctx.image(hdr).view, ctx.layout(hdr), ctx.device.nearest_clamp)
        .storage(2, ldr_image.view)
        .push(ctx.device, ctx.cmd, pipe);
    vkCmdDispatch(ctx.cmd, (ldr_image.extent.width + 7) / 8, (ldr_image.extent.height + 7) / 8, 1);
  });
  return out;
}

}  // namespace shafts
