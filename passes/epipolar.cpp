#include "passes/epipolar.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "engine/scene/shadow_fit.h"
#include "engine/vk/pass_builder.h"

namespace shafts {

// Samples along a line (FrameSpec::epipolar_samples), measured with `shafts
// bench --methods epipolar,raymarch,froxel --steps 16,32,64 --froxel-depths
// 16,32,64 --epipolar-samples 32,64,128,256,512 --frames 3
// --reference-steps 256` at 640 x 480 on lavapipe, the machine loaded
// (builds beside it), against the 256-step ray march: shafts-region relative
// RMSE, frame wall ms median (the frame without shafts: valley 134, cumulus
// 428; bench/results/2026-12-17-epipolar-640x480):
//   samples   32      64      128     256     512
//   valley    0.0406  0.0147  0.00836 0.00594 0.00482
//             257     270     287     375     522
//   cumulus   0.0199  0.0110  0.00552 0.00396 0.00315
//             556     590     600     812     1092
// (same run: the froxels at depth 32 / 64, valley 0.0163 / 0.0145 in 266 /
// 321 ms, cumulus 0.00581 / 0.00531 in 617 / 698 ms; the ray march at 32
// steps, valley 0.00874 in 1030 ms, cumulus 0.0109 in 4580 ms). 128 is the
// knee: 256 takes 28-30% off the error for 1.6-2.2x the shafts' wall time
// over the frame without them. At 128, valley is as accurate as the 32-step
// ray march in 0.28x its frame time. (An earlier run of the same command, the
// errors the same to three digits: valley 172 / 184 / 211 / 327 / 401 ms,
// the frame without shafts 145.)
//
// Every kEpipolarInitialStep-th sample marched (valley, the same settings,
// one run each): 16 gave 0.0267 / 0.00908 at 64 / 256 samples, 8 gives
// 0.0147 / 0.00594 for about the same ratio of frame time to the frame
// without shafts (1.76 -> 1.74 at 64 samples): the discontinuities already
// take most marches, and between them the shafts' edges need the finer
// spacing. kEpipolarSteps = 64: on the analytic wall (tests/shafts_test.cpp)
// relative L1 0.0202 at 64 steps, 0.0174 at 256 (initial step 16).
// kEpipolarLines = 512 (Yusov's default) and the depth threshold 0.1, valley
// at 128 samples, one run each (shafts-region error; frame ms against the
// frame without shafts in the same run): threshold 0.1 0.00836 (306 / 147),
// 0.03 0.00698 (388 / 133: more jumps marched and fewer pixels matched, 17%
// less error for 1.6x the shafts' time, as 256 samples give 29% less), 0.3
// 0.0203 (268 / 113); 256 lines 0.0107 (309 / 131), 1024 lines 0.00822
// (291 / 112): past 512 the lines are not what is left.
//
// The 1D min/max trees of Chen et al. 2011 in rectified shadow-map space
// (glsl/epipolar_tree.glsl; FrameSpec::epipolar_trees, `--epipolar-trees`)
// let each march skip the shadow test on the lit and the shadowed runs of
// its line. What they could save at most, measured before them as the
// marches at 1 step against 64 (valley 640x480, 5 frames, two interleaved
// rounds, the same binary): the frame 189 / 198 -> 168 / 184 ms at 128
// samples, 353 / 378 -> 283 / 282 ms at 512 (the frame without shafts
// 96-110 ms), i.e. the marches are 16-36% of the shafts' wall time; the rest
// is the passes over every sample and every pixel, which the trees do not
// touch. The steps stay the plain march's (the same quadrature, the same
// image: tests/epipolar_tree_test.cpp finds no pixel changed); where a node
// says lit, a step only adds its extinction, where it says shadowed it skips
// the filter; with clouds G_p is still read at every terrain-lit step.
// Measured (`shafts bench SCENE --only --methods epipolar --reference-steps
// 64 --frames 10 --epipolar-samples 128,512`, 640x480, lavapipe on 2 cores
// beside other builds, main's binary and this one alternated ABBA; the
// shafts' cost = frame wall ms less the frame without shafts in the same
// run, median (min-max) over the rounds; errors unchanged to every digit):
//   block (texels)       main (no trees)  4                16
//   steps decided        -                0.91 / 0.90      0.80 / 0.70
//   valley   128         91 (79-103)      109 (106-112)    85 (74-96)
//            512         252 (225-279)    300 (294-306)    250 (233-266)
//   cumulus  128         143 (135-150)    136 (100-172)    135 (126-143)
//            512         341 (292-390)    340 (266-414)    371 (322-419)
// (steps decided: valley 320x180, sun ahead / behind; block 8 decides 0.86 /
// 0.83.) A four-round run of main against block 4 agrees (valley 148 -> 178
// ms at 128 samples, 498 -> 515 at 512; cumulus 229 -> 335, 878 -> 953), and
// more samples do not turn it (block 16, valley, 5 frames, two rounds: 611 ->
// 676 ms at 1024, 1204 -> 1315 at 2048). So on lavapipe the trees cost what
// they save and are off by default: the rows are rebuilt every frame (512
// lines x up to 2 n entries of block fetches, as many fetches as the marches'
// own shadow tests at 128 samples with 4-texel blocks), and lavapipe runs
// both sides of the march's branch for a SIMD batch whose lanes disagree
// (a tested step beside a decided one), so a batch saves only where all its
// lanes are decided. Block 16 (one map texel per 16^2, entries of 16 texels)
// gives rows of 4x fewer entries than block 4, each as few fetches, for
// 0.1-0.2 fewer steps decided: the better of the two, kEpipolarTreeBlock.
// The block min/max map (4M shadow-map fetches) is kept with the shadow map,
// so a steady frame does not pay for it.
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
  PassBuilder b(g, "shafts_epipolar_minmax", PassType::Compute);
  b.sampled(shadow_map, Access::DepthSampledCompute, Sampler::Nearest);
  ImageHandle out = b.storage(into, Access::StorageWriteCompute);
  b.record([out](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("epipolar_minmax", [&](Device& d) {
      return create_compute_pipeline(d, "epipolar_minmax", "epipolar_minmax.comp", bind.layout(),
                                     sizeof(int32_t));
    });
    bind.push(ctx, pipe);
    const auto block = int32_t(kEpipolarTreeBlock);
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof(block), &block);
    dispatch_threads(ctx, ctx.image(out).extent);
  });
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
  using Push = gpu::EpipolarPush;  // glsl/shared_types.h, as the shaders read it
  const Push push{layout.lines,        layout.samples,
                  layout.initial_step, layout.steps,
                  float(layout.far),   float(layout.depth_threshold),
                  layout.tree_entries, float(layout.tree_spacing)};
  auto pipeline = [push](PassContext& ctx, const PassBindings& bind, const char* name,
                         const char* shader) {
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      return create_compute_pipeline(d, name, shader, bind.layout(), sizeof(Push));
    });
    bind.push(ctx, pipe);
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof(push), &push);
  };
  auto over_samples = [layout](PassContext& ctx) {
    dispatch_threads(ctx, layout.lines, layout.samples);
  };
  const bool clouds = cloud_density.has_value();
  auto declare_clouds = [&](PassBuilder& b) {
    if (clouds) {
      b.sampled(*in.cloud_attenuation, Access::SampledCompute, Sampler::Linear)
          .sampled(*cloud_density, Access::SampledCompute, Sampler::Linear);
    }
  };

  ImageHandle coords;
  {
    PassBuilder b(g, "shafts_epipolar_coords", PassType::Compute);
    b.uniforms().sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest);
    coords = b.storage(g.create_image(desc("epipolar_coords")), Access::StorageWriteCompute);
    b.record([pipeline, over_samples](PassContext& ctx, const PassBindings& bind) {
      pipeline(ctx, bind, "epipolar_coords", "epipolar_coords.comp");
      over_samples(ctx);
    });
  }
  ImageHandle sources;
  {
    PassBuilder b(g, "shafts_epipolar_refine", PassType::Compute);
    b.sampled(coords, Access::SampledCompute, Sampler::Nearest);
    sources = b.storage(g.create_image(desc("epipolar_sources")), Access::StorageWriteCompute);
    b.record([pipeline, over_samples](PassContext& ctx, const PassBindings& bind) {
      pipeline(ctx, bind, "epipolar_refine", "epipolar_refine.comp");
      over_samples(ctx);
    });
  }
  std::optional<ImageHandle> tree;
  if (trees) {
    if (!shadow_minmax) {
      const uint32_t size = g.image(in.shadow_map).desc.extent.width;
      shadow_minmax =
          epipolar_minmax_pass(g, in.shadow_map, g.create_image(epipolar_minmax_desc(size)));
    }
    PassBuilder b(g, "shafts_epipolar_tree", PassType::Compute);
    b.uniforms()
        .sampled(in.shadow_map, Access::DepthSampledCompute, Sampler::ShadowCompare)
        .sampled(*shadow_minmax, Access::SampledCompute, Sampler::Nearest);
    ImageDesc d;
    d.name = "epipolar_tree";
    d.format = VK_FORMAT_R32G32_SFLOAT;
    // x: the line, y: the levels' nodes stacked (glsl/epipolar_tree.glsl).
    d.extent = ImageExtent::absolute(layout.lines, 2 * layout.tree_entries - 1);
    tree = b.storage(g.create_image(d), Access::StorageWriteCompute);
    b.record([pipeline, lines = layout.lines](PassContext& ctx, const PassBindings& bind) {
      pipeline(ctx, bind, "epipolar_tree", "epipolar_tree.comp");
      vkCmdDispatch(ctx.cmd, (lines + 63) / 64, 1, 1);  // local size 64 x 1
    });
  }
  ImageHandle march_r, march_m;
  {
    PassBuilder b(g, "shafts_epipolar_march", PassType::Compute);
    b.uniforms()
        .sampled(in.gsun_table, Access::SampledCompute, Sampler::Linear)
        .sampled(in.shadow_map, Access::DepthSampledCompute, Sampler::ShadowCompare)
        .sampled(coords, Access::SampledCompute, Sampler::Nearest);
    march_r =
        b.storage(g.create_image(desc("epipolar_march_rayleigh")), Access::StorageWriteCompute);
    march_m = b.storage(g.create_image(desc("epipolar_march_mie")), Access::StorageWriteCompute);
    declare_clouds(b);
    if (tree) b.sampled(*tree, Access::SampledCompute, Sampler::Nearest);
    b.record([clouds, trees, pipeline, over_samples](PassContext& ctx, const PassBindings& bind) {
      if (clouds && trees)
        pipeline(ctx, bind, "epipolar_march_clouds_trees", "epipolar_march_clouds_trees.comp");
      else if (clouds)
        pipeline(ctx, bind, "epipolar_march_clouds", "epipolar_march_clouds.comp");
      else if (trees)
        pipeline(ctx, bind, "epipolar_march_trees", "epipolar_march_trees.comp");
      else
        pipeline(ctx, bind, "epipolar_march", "epipolar_march.comp");
      over_samples(ctx);
    });
  }
  ImageHandle sum_r, sum_m;
  {
    PassBuilder b(g, "shafts_epipolar_interpolate", PassType::Compute);
    b.sampled(sources, Access::SampledCompute, Sampler::Nearest)
        .sampled(march_r, Access::SampledCompute, Sampler::Nearest)
        .sampled(march_m, Access::SampledCompute, Sampler::Nearest);
    sum_r = b.storage(g.create_image(desc("epipolar_rayleigh")), Access::StorageWriteCompute);
    sum_m = b.storage(g.create_image(desc("epipolar_mie")), Access::StorageWriteCompute);
    b.record([pipeline, over_samples](PassContext& ctx, const PassBindings& bind) {
      pipeline(ctx, bind, "epipolar_interpolate", "epipolar_interpolate.comp");
      over_samples(ctx);
    });
  }
  PassBuilder b(g, "shafts_epipolar_apply", PassType::Compute);
  b.uniforms()
      .sampled(in.ray_end, Access::SampledCompute, Sampler::Nearest)
      .sampled(coords, Access::SampledCompute, Sampler::Nearest)
      .sampled(sum_r, Access::SampledCompute, Sampler::Nearest)
      .sampled(sum_m, Access::SampledCompute, Sampler::Nearest);
  ImageHandle out = b.storage(hdr, Access::StorageReadWriteCompute);
  ImageHandle st = b.storage(stats, Access::StorageWriteCompute);
  b.record([out, pipeline](PassContext& ctx, const PassBindings& bind) {
    pipeline(ctx, bind, "epipolar_apply", "epipolar_apply.comp");
    dispatch_threads(ctx, ctx.image(out).extent);
  });
  return {out, st};
}

}  // namespace shafts
