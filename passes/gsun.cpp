#include "passes/gsun.h"

#include "engine/vk/pass_builder.h"
#include "glsl/shared_types.h"

namespace shafts {

ImageDesc gsun_table_desc() {
  // RGBA32F: optical depth along the horizon exceeds what fp16 transmittance
  // could hold (see gsun_table.glsl); the table is small (256x128, 512 KiB).
  return {"gsun_table", VK_FORMAT_R32G32B32A32_SFLOAT,
          ImageExtent::absolute(SHAFTS_GSUN_WIDTH, SHAFTS_GSUN_HEIGHT)};
}

ImageHandle gsun_pass(Graph& g, ImageHandle table) {
  PassBuilder b(g, "gsun", PassType::Compute);
  b.uniforms();
  ImageHandle out = b.storage(table, Access::StorageWriteCompute);
  b.record([](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("gsun", [&](Device& d) {
      return create_compute_pipeline(d, "gsun", "gsun.comp", bind.layout(), 0);
    });
    bind.push(ctx, pipe);
    dispatch_threads(ctx, SHAFTS_GSUN_WIDTH, SHAFTS_GSUN_HEIGHT);
  });
  return out;
}

}  // namespace shafts
