#include "passes/epipolar.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "engine/scene/shadow_fit.h"
#include "engine/vk/pass_builder.h"

namespace shafts {

// Samples along a line (FrameSpec::epipolar_samples): 128 is the knee of the
// error against the time (256 takes 28-30% off the error for 1.6-2.2x the
// shafts' wall time): bench/results/2026-12-17-epipolar-640x480, whose
// NOTES.md also has the runs that chose the initial step, the steps, the
// lines and the depth threshold (passes/epipolar.h).
//
// The 1D min/max trees of Chen et al. 2011 in rectified shadow-map space
// (glsl/epipolar_tree.glsl; FrameSpec::epipolar_trees) let each march skip
// the shadow test on the lit and the shadowed runs of its line: where a node
// says lit a step only adds its extinction, where it says shadowed it skips
// the filter (with clouds G_p is still read at every terrain-lit step), so
// the image is the plain march's (tests/epipolar_tree_test.cpp). They are off
// by default because on lavapipe they cost what they save: the rows are
// rebuilt every frame, and lavapipe runs both sides of the march's branch
// for a SIMD batch whose lanes disagree. Block 16 (kEpipolarTreeBlock)
// decides fewer steps than block 4 but builds rows of 4x fewer entries, the
// better of the two (the same NOTES.md). The block min/max map is kept with
// the shadow map, so a steady frame does not pay for it.
bool epipolar_trees_apply(const FrameSpec& spec) {
  return spec.has_shafts() && spec.shaft_method == ShaftMethod::Epipolar && spec.has_terrain() &&
         spec.epipolar_trees;
}

EpipolarLayout epipolar_layout(const FrameSpec& spec, const ShaftSlicing& s) {
  EpipolarLayout layout;
  layout.samples = std::max(spec.epipolar_samples, 2u);
  // A little beyond, so rounding never puts a shadowed point past it.
  layout.far = std::max(s.shielded_farthest() * 1.001, 1.0);
  if (epipolar_trees_apply(spec)) {
    // A row reaches as far along the shadow map as a ray can before pc.far
    // (its texels per metre at most the norm of the fit's xy rows) and no
    // farther than the map's far corner from the camera's point; steps past
    // the row's end are tested plainly.
    const glm::dmat4 m = shadow_fit(spec);
    const double size = spec.shadow_map_size;
    const glm::dvec4 c0 = m * glm::dvec4(0.0, 0.0, 0.0, 1.0);
    const glm::dvec2 o = (glm::dvec2(c0) / c0.w * 0.5 + 0.5) * size;
    double per_metre = 0;
    for (int row = 0; row < 2; ++row)
      for (int col = 0; col < 3; ++col) per_metre += m[col][row] * m[col][row];
    per_metre = std::sqrt(per_metre) / std::abs(c0.w) * 0.5 * size;
    const double to_corner = glm::length(o - size / 2) + size * std::sqrt(0.5) + 2;
    const double reach = std::min(layout.far * per_metre, to_corner);
    const auto entries = uint32_t(std::clamp(std::ceil(reach / layout.tree_spacing) + 1, 2.0,
                                             double(kEpipolarMaxTreeEntries)));
    layout.tree_entries = std::bit_ceil(entries);
  }
  return layout;
}

ImageDesc epipolar_minmax_desc(uint32_t shadow_map_size) {
  const uint32_t b = (shadow_map_size + kEpipolarTreeBlock - 1) / kEpipolarTreeBlock;
  return {"shafts_epipolar_minmax", VK_FORMAT_R32G32_SFLOAT, ImageExtent::absolute(b, b)};
}

ImageHandle epipolar_minmax_pass(Graph& g, ImageHandle shadow_map, ImageHandle into) {
  ImageHandle out = into;
  ComputePass(g, "shafts_epipolar_minmax", "epipolar_minmax.comp")
      .sampled(shadow_map, Access::DepthSampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageWriteCompute)
      .push(int32_t(kEpipolarTreeBlock))
      .dispatch_over(out);
  return out;
}

ShaftResult shafts_epipolar_pass(Graph& g, const SliceInputs& in,
                                 std::optional<ImageHandle> cloud_density,
                                 const EpipolarLayout& layout, ImageHandle hdr, ImageHandle stats,
                                 std::optional<ImageHandle> shadow_minmax) {
  if (in.cloud_attenuation.has_value() != cloud_density.has_value())
    throw std::logic_error("epipolar: clouds need both their attenuation buffer and density");
  if (layout.lines < 1 || layout.samples < 2 || layout.initial_step < 1 || layout.steps < 1)
    throw std::invalid_argument("epipolar: needs a line, two samples, one step");
  const bool trees = layout.tree_entries > 0;
  if (trees && (!std::has_single_bit(layout.tree_entries) ||
                layout.tree_entries > kEpipolarMaxTreeEntries || !(layout.tree_spacing > 0)))
    throw std::invalid_argument("epipolar: the trees' entries are a power of 2 up to the most");
  // RGBA32F: the per-metre values span as many decades as the froxels'
  // (passes/froxel.cpp), and the sample positions need more than fp16's 11 bits.
  auto desc = [&layout](const char* name) {
    ImageDesc x;
    x.name = name;
    x.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    // x: the line, y: the sample along it (lavapipe's SIMD lanes run along x:
    // epipolar_coords.comp says why).
    x.extent = ImageExtent::absolute(layout.lines, layout.samples);
    return x;
  };
  // glsl/shared_types.h, as the shaders read it
  const gpu::EpipolarPush push{layout.lines,        layout.samples,
                               layout.initial_step, layout.steps,
                               float(layout.far),   float(layout.depth_threshold),
                               layout.tree_entries, float(layout.tree_spacing)};
  const bool clouds = cloud_density.has_value();

  ImageHandle coords = g.create_image(desc("epipolar_coords"));
  ComputePass(g, "shafts_epipolar_coords", "epipolar_coords.comp")
      .uniforms()
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .storage(coords, Access::StorageWriteCompute)
      .push(push)
      .dispatch(layout.lines, layout.samples);
  ImageHandle sources = g.create_image(desc("epipolar_sources"));
  ComputePass(g, "shafts_epipolar_refine", "epipolar_refine.comp")
      .sampled(coords, Access::SampledCompute, Sampler::Nearest)
      .storage(sources, Access::StorageWriteCompute)
      .push(push)
      .dispatch(layout.lines, layout.samples);
  std::optional<ImageHandle> tree;
  if (trees) {
    if (!shadow_minmax) {
      const uint32_t size = g.image(in.shadow_map).desc.extent.width;
      shadow_minmax =
          epipolar_minmax_pass(g, in.shadow_map, g.create_image(epipolar_minmax_desc(size)));
    }
    ImageDesc d;
    d.name = "epipolar_tree";
    d.format = VK_FORMAT_R32G32_SFLOAT;
    // x: the line, y: the levels' nodes stacked (glsl/epipolar_tree.glsl).
    d.extent = ImageExtent::absolute(layout.lines, 2 * layout.tree_entries - 1);
    tree = g.create_image(d);
    ComputePass(g, "shafts_epipolar_tree", "epipolar_tree.comp")
        .uniforms()
        .sampled(in.shadow_map, Access::DepthSampledCompute, Sampler::ShadowCompare)
        .sampled(*shadow_minmax, Access::SampledCompute, Sampler::Nearest)
        .storage(*tree, Access::StorageWriteCompute)
        .push(push)
        .dispatch_groups((layout.lines + 63) / 64);  // local size 64 x 1
  }
  ImageHandle march_r = g.create_image(desc("epipolar_march_rayleigh")),
              march_m = g.create_image(desc("epipolar_march_mie"));
  {
    ComputePass b(g, "shafts_epipolar_march",
                  clouds && trees ? "epipolar_march_clouds_trees.comp"
                  : clouds        ? "epipolar_march_clouds.comp"
                  : trees         ? "epipolar_march_trees.comp"
                                  : "epipolar_march.comp");
    b.uniforms()
        .sampled(in.gsun_table, Access::SampledCompute, Sampler::Linear)
        .sampled(in.shadow_map, Access::DepthSampledCompute, Sampler::ShadowCompare)
        .sampled(coords, Access::SampledCompute, Sampler::Nearest)
        .storage(march_r, Access::StorageWriteCompute)
        .storage(march_m, Access::StorageWriteCompute);
    if (clouds) {
      b.sampled(*in.cloud_attenuation, Access::SampledCompute, Sampler::Linear)
          .sampled(*cloud_density, Access::SampledCompute, Sampler::Linear);
    }
    if (tree) b.sampled(*tree, Access::SampledCompute, Sampler::Nearest);
    b.push(push).dispatch(layout.lines, layout.samples);
  }
  ImageHandle sum_r = g.create_image(desc("epipolar_rayleigh")),
              sum_m = g.create_image(desc("epipolar_mie"));
  ComputePass(g, "shafts_epipolar_interpolate", "epipolar_interpolate.comp")
      .sampled(sources, Access::SampledCompute, Sampler::Nearest)
      .sampled(march_r, Access::SampledCompute, Sampler::Nearest)
      .sampled(march_m, Access::SampledCompute, Sampler::Nearest)
      .storage(sum_r, Access::StorageWriteCompute)
      .storage(sum_m, Access::StorageWriteCompute)
      .push(push)
      .dispatch(layout.lines, layout.samples);
  ImageHandle out = hdr, st = stats;
  ComputePass(g, "shafts_epipolar_apply", "epipolar_apply.comp")
      .uniforms()
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .sampled(coords, Access::SampledCompute, Sampler::Nearest)
      .sampled(sum_r, Access::SampledCompute, Sampler::Nearest)
      .sampled(sum_m, Access::SampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageReadWriteCompute)
      .storage(st, Access::StorageWriteCompute)
      .push(push)
      .dispatch_over(out);
  return {out, st};
}

}  // namespace shafts
