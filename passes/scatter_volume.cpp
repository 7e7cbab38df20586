#include "passes/scatter_volume.h"

#include <algorithm>
#include <cmath>

#include "engine/vk/pass_builder.h"

namespace shafts {

// Resolution (glsl/shared_types.h, SHAFTS_SCATTER_VOLUME_*): 64 x 64 x 32,
// 2 steps per depth. The error is the 2D grid's (far along a ray the
// altitude changes by kilometres per degree of elevation), so more depths or
// steps do not lower it: 64 x 64 takes the terrain's aerial perspective
// against the CPU integral (tests/terrain_test.cpp) from 2.7e-3 at 32 x 32 to
// 8.0e-4, below a 16-step integral per fragment (9.0e-4), and 128 x 128 gains
// nothing; the subtract slices' error against the ray march is that of
// I_v's 16-point quadrature at every size.
// Depths are spaced quadratically (scatter_volume.glsl) out to:
double scatter_volume_far(const FrameSpec& spec, const ShaftSlicing& s) {
  double far = 0;
  if (spec.has_terrain()) {
    const Box3& box = spec.scene->terrain->mesh.bounds;
    const glm::dvec3 lo = box.lo - spec.camera.position, hi = box.hi - spec.camera.position;
    for (int i = 0; i < 8; ++i)
      far = std::max(far, glm::length(glm::dvec3((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y,
                                                 (i & 4) ? hi.z : lo.z)));
  }
  // The subtract methods' slices read it out to the shielded bound's farthest
  // point (the full-volume baseline and the ray march integrate their own
  // I_v). That reach is taken for every method, none included, from the
  // bound the subtract methods would have in this view: the terrain's aerial
  // perspective comes from the same volume, and with `far` set by the method
  // the frames that the stability suite and the bench compare had different
  // terrain under the same shafts. Measured where the bound reaches beyond
  // the terrain, the stability case "camera at 200 km looking at the terrain
  // and the limb" (far 456 km for the other methods, 466 km for subtract):
  // the terrain's pixels differed by up to 25%, and that, not the shafts,
  // was subtract's relative RMSE against the ray march, 0.0197 (0.00305
  // with the air below the ground at the ground's density, scatter_volume.comp;
  // 0.00117 with both, the shafts' whole effect being 0.00133). Its cost: the
  // other methods' terrain is read from depth slices spread a little farther;
  // 8 km up looking down at 35 deg the terrain's aerial perspective is within
  // 0.0096 of the CPU integral instead of 0.0072 (tests/terrain_test.cpp,
  // AerialPerspectiveOfTerrainFromAbove*; valley's own camera: 8.5e-4 now).
  // The bound does not depend on the method (only the slabs' range does), so
  // a frame with shafts has it in `slicing`; a frame without (method none)
  // takes the bound alone (shaft_bound), without the slabs and I_v's
  // constant densities.
  far = std::max(far,
                 spec.has_shafts() ? s.shielded_farthest() : shaft_bound(spec).shielded_farthest());
  // A little beyond, so rounding never puts a reader past the last slice.
  return std::max(far * 1.001, 1.0);
}

ScatterVolume scatter_volume_pass(Graph& g, ImageHandle gsun_table) {
  auto desc = [](const char* name) {
    ImageDesc d;
    d.name = name;
    // RGBA32F: the means per metre span ~1e-9 .. 1e-1 /m over the media the
    // stability suite renders, beyond fp16's normal range without a scale;
    // the three images are 32 x 32 x 64 texels, 1 MiB each.
    d.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    d.extent = ImageExtent::absolute(SHAFTS_SCATTER_VOLUME_WIDTH, SHAFTS_SCATTER_VOLUME_HEIGHT,
                                     SHAFTS_SCATTER_VOLUME_DEPTH);
    d.type = VK_IMAGE_TYPE_3D;
    return d;
  };
  ScatterVolume v{g.create_image(desc("scatter_rayleigh")), g.create_image(desc("scatter_mie")),
                  g.create_image(desc("scatter_extinction"))};
  // One thread per column of depth slices: each integrates along its ray.
  ComputePass(g, "scatter_volume", "scatter_volume.comp")
      .uniforms()
      .sampled(gsun_table, Access::SampledCompute, Sampler::Linear)
      .storage(v.rayleigh, Access::StorageWriteCompute)
      .storage(v.mie, Access::StorageWriteCompute)
      .storage(v.extinction, Access::StorageWriteCompute)
      .dispatch(SHAFTS_SCATTER_VOLUME_WIDTH, SHAFTS_SCATTER_VOLUME_HEIGHT);
  return v;
}

}  // namespace shafts
