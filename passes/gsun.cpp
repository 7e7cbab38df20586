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
  ImageHandle out = table;
  ComputePass(g, "gsun", "gsun.comp")
      .uniforms()
      .storage(out, Access::StorageWriteCompute)
      .dispatch(SHAFTS_GSUN_WIDTH, SHAFTS_GSUN_HEIGHT);
  return out;
}

}  // namespace shafts
