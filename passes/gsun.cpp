#include "passes/gsun.h"

#include "engine/vk/record.h"
#include "glsl/shared_types.h"

namespace shafts {

ImageDesc gsun_table_desc() {
  // RGBA32F: optical depth along the horizon exceeds what fp16 transmittance
  // could hold (see gsun_table.glsl); the table is small (256x128, 512 KiB).
  return {"gsun_table", VK_FORMAT_R32G32B32A32_SFLOAT,
          ImageExtent::absolute(SHAFTS_GSUN_WIDTH, SHAFTS_GSUN_HEIGHT)};
}

ImageHandle gsun_pass(Graph& g, ImageHandle table) {
  PassId p = g.add_pass("gsun", PassType::Compute);
  ImageHandle out = g.write(p, table, Access::StorageWriteCompute);
  g.set_record(p, [out](PassContext& ctx) {
    const Pipeline& pipe = ctx.pipeline("gsun", [](Device& d) {
      return create_compute_pipeline(
          d, "gsun", "gsun.comp",
          {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
           {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}},
          0);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe.pipeline);
    DescriptorWriter()
        .uniform(0, ctx.uniforms)
        .storage(1, ctx.image(out).view)
        .push(ctx.device, ctx.cmd, pipe);
    vkCmdDispatch(ctx.cmd, (SHAFTS_GSUN_WIDTH + 7) / 8, (SHAFTS_GSUN_HEIGHT + 7) / 8, 1);
  });
  return out;
}

}  // namespace shafts
