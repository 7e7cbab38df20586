#include "passes/froxel.h"

#include <algorithm>
#include <stdexcept>

#include "engine/vk/pass_builder.h"

namespace shafts {

// Grid depth (FrameSpec::froxel_depth): past 32 the error stops falling
// (11% less at 64 for 1.4-1.9x the shafts' wall time), since what is left is
// the grid's resolution across the screen (kFroxelTile), not its depth; so
// the default is 32 (the sweep: bench/results/2026-12-17-epipolar-640x480/
// NOTES.md). The wall time grows with depth far beyond the passes' GPU times
// (lavapipe's timestamps miss most of a compute pass; bench/README.md):
// compare by wall time.
//
// Across the screen, kFroxelTile = 8 pixels (Wronski's 160 x 90 grid for
// 1920 x 1080 is 12): not swept. Known leak: a pixel reads its nodes at its
// own ray end, and a node a few pixels lower may have gone under a grazing
// floor before that distance, where every point reads shadowed (the surface
// above casts it); that shadow is taken out of the pixel. Neither depth nor
// tile size removes it; at 64x36 (stability suite) it dominates. Ending each
// node's ray at its own pixels' depth instead drops real shadow wherever a
// pixel's nodes end nearer than it (valley's error tripled: the same NOTES.md).
FroxelGrid froxel_grid(const FrameSpec& spec, const ShaftSlicing& s) {
  FroxelGrid grid;
  grid.width = (spec.width + kFroxelTile - 1) / kFroxelTile + 1;
  grid.height = (spec.height + kFroxelTile - 1) / kFroxelTile + 1;
  grid.depth = std::max(spec.froxel_depth, 1u);
  // A little beyond, so rounding never puts a shadowed point past the last node.
  grid.far = std::max(s.shielded_farthest() * 1.001, 1.0);
  return grid;
}

ShaftResult shafts_froxel_pass(Graph& g, const SliceInputs& in,
                               std::optional<ImageHandle> cloud_density, const FroxelGrid& grid,
                               ImageHandle hdr, ImageHandle stats) {
  if (in.cloud_attenuation.has_value() != cloud_density.has_value())
    throw std::logic_error("froxel: clouds need both their attenuation buffer and density");
  if (grid.width < 2 || grid.height < 2 || grid.depth < 1)
    throw std::invalid_argument("froxel: the grid needs 2 x 2 nodes and one cell");
  // RGBA32F: the means per metre span ~1e-9 .. 1e-1 /m over the media the
  // stability suite renders (as the scattering volume's, passes/scatter_volume.cpp).
  auto desc = [](const char* name, uint32_t w, uint32_t h, uint32_t d) {
    ImageDesc x;
    x.name = name;
    x.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    x.extent = ImageExtent::absolute(w, h, d);
    x.type = VK_IMAGE_TYPE_3D;
    return x;
  };
  const gpu::FroxelPush push{grid.width, grid.height, grid.depth, grid.samples,
                             float(grid.far)};  // glsl/shared_types.h, as the shaders read it

  // The cells.
  ImageHandle cell_r =
                  g.create_image(desc("froxel_cell_rayleigh", grid.width, grid.height, grid.depth)),
              cell_m = g.create_image(desc("froxel_cell_mie", grid.width, grid.height, grid.depth)),
              cell_x = g.create_image(
                  desc("froxel_cell_extinction", grid.width, grid.height, grid.depth));
  {
    ComputePass b(g, "shafts_froxel_scatter",
                  cloud_density ? "froxel_scatter_clouds.comp" : "froxel_scatter.comp");
    b.uniforms()
        .sampled(in.gsun_table, Access::SampledCompute, Sampler::Linear)
        .sampled(in.shadow_map, Access::DepthSampledCompute, Sampler::ShadowCompare)
        .storage(cell_r, Access::StorageWriteCompute)
        .storage(cell_m, Access::StorageWriteCompute)
        .storage(cell_x, Access::StorageWriteCompute);
    if (cloud_density) {
      b.sampled(*in.cloud_attenuation, Access::SampledCompute, Sampler::Linear)
          .sampled(*cloud_density, Access::SampledCompute, Sampler::Linear);
    }
    b.push(push).dispatch(grid.width, grid.height, grid.depth);
  }
  // Front to back.
  ImageHandle sum_r =
                  g.create_image(desc("froxel_rayleigh", grid.width, grid.height, grid.depth + 1)),
              sum_m = g.create_image(desc("froxel_mie", grid.width, grid.height, grid.depth + 1));
  ComputePass(g, "shafts_froxel_integrate", "froxel_integrate.comp")
      .sampled(cell_r, Access::SampledCompute, Sampler::Nearest)
      .sampled(cell_m, Access::SampledCompute, Sampler::Nearest)
      .sampled(cell_x, Access::SampledCompute, Sampler::Nearest)
      .storage(sum_r, Access::StorageWriteCompute)
      .storage(sum_m, Access::StorageWriteCompute)
      .push(push)
      .dispatch(grid.width, grid.height);
  // Per pixel.
  ImageHandle out = hdr, st = stats;
  ComputePass(g, "shafts_froxel_apply", "froxel_apply.comp")
      .uniforms()
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .sampled(sum_r, Access::SampledCompute, Sampler::Linear)
      .sampled(sum_m, Access::SampledCompute, Sampler::Linear)
      .storage(out, Access::StorageReadWriteCompute)
      .storage(st, Access::StorageWriteCompute)
      .push(push)
      .dispatch_over(out);
  return {out, st};
}

}  // namespace shafts
