// Shafts by epipolar sampling (beyond the paper; Engelhardt & Dachsbacher
// 2010, "Epipolar sampling for shadows and crepuscular rays in participating
// media with single scattering"; the layout of Yusov 2013, GPU Pro 5): the
// shafts radiate from the sun's point on the screen, so along a line through
// it (an epipolar line) what the shadows remove varies smoothly except where
// the ray end jumps. Samples are placed along lines from that point to the
// screen's border, only some of them ray-marched (a regular initial set and
// both ends of every depth discontinuity), the others interpolated along
// their line, and every pixel interpolated, depth-aware, between the two
// nearest lines; pixels no sample matches are marched themselves. With the
// sun behind the camera the lines converge on the anti-sun point (where the
// same projection puts the epipole); off screen they start where they enter
// it. Compute passes and images, all in the render graph (the first two
// only with the min/max trees, below):
//   shafts_epipolar_minmax       the shadow map's block min/max (kept with it)
//   shafts_epipolar_tree         per line its 1D min/max tree in rectified
//                                shadow-map space (glsl/epipolar_tree.glsl)
//   shafts_epipolar_coords       samples: screen point, ray end, valid, marched
//   shafts_epipolar_refine       samples: the marched neighbours each interpolates
//   shafts_epipolar_march        marched samples: missing Rayleigh and Mie, per metre
//   shafts_epipolar_interpolate  every sample, along its line
//   shafts_epipolar_apply        hdr - missing, clamped, counted
// What is marched is what the froxels' cells hold (passes/froxel.h): V from
// the shadow map, G_p from the clouds' attenuation buffer, the cloud density
// in the extinction; taken out of the unshadowed buffer like every method.
// With `--epipolar-trees on` (and terrain) the marches take the shadow test
// from the 1D min/max trees of Chen et al. 2011: the same midpoint steps,
// the shadow map read only where the tree cannot tell lit from shadowed, so
// the same image; with clouds G_p is still read at every terrain-lit step.
// Off by default: on lavapipe building the trees costs what the marches
// save (passes/epipolar.cpp has the numbers). Pixels none of the four samples
// match take the nearest matching one of the 4 x 4 around them, else the
// nearest in depth, rather than a march of their own (glsl/epipolar_apply.comp
// says why and what it measured).
// Images: x is the line, y the sample along it (glsl/epipolar_coords.comp).
// Shaders glsl/epipolar*.
#pragma once
#include <cstdint>

#include "passes/shafts.h"

namespace shafts {

// Measured choices at passes/epipolar.cpp.
constexpr uint32_t kEpipolarLines = 512;
constexpr uint32_t kEpipolarInitialStep = 8;
constexpr uint32_t kEpipolarSteps = 64;
constexpr double kEpipolarDepthThreshold = 0.1;
// The most entries of a min/max tree's row: the tree image's 2 n - 1 rows
// within the 4096 every Vulkan device allows (32768 texels at 16 per entry,
// beyond the far corner of a 2048^2 map from any camera above it; steps past
// a row's end are tested plainly).
constexpr uint32_t kEpipolarMaxTreeEntries = 2048;
// Shadow-map texels per side of the block min/max map's blocks, and per entry
// of a tree's row (measured at passes/epipolar.cpp).
constexpr uint32_t kEpipolarTreeBlock = 16;

struct EpipolarLayout {
  uint32_t lines = kEpipolarLines;
  uint32_t samples = 0;  // along each line (FrameSpec::epipolar_samples)
  uint32_t initial_step = kEpipolarInitialStep;
  uint32_t steps = kEpipolarSteps;
  double far = 1;  // the farthest point where a shadow is possible (m)
  double depth_threshold = kEpipolarDepthThreshold;
  // The min/max trees: entries per row (a power of 2; 0: no trees), each
  // tree_spacing shadow-map texels long (glsl/epipolar_tree.glsl).
  uint32_t tree_entries = 0;
  double tree_spacing = kEpipolarTreeBlock;
};

// Whether the frame's epipolar marches use the min/max trees: with terrain
// (its shadow map is what they classify) and FrameSpec::epipolar_trees.
bool epipolar_trees_apply(const FrameSpec& spec);
// The shadow map's block min/max map the trees are made from
// (glsl/epipolar_minmax.comp): made from the shadow map alone, so kept with it.
ImageDesc epipolar_minmax_desc(uint32_t shadow_map_size);
ImageHandle epipolar_minmax_pass(Graph& g, ImageHandle shadow_map, ImageHandle into);

// The layout for `spec`, with `far` from the frame's `slicing` (the shielded
// volume's bound inside the view volume, as the froxels' far node).
EpipolarLayout epipolar_layout(const FrameSpec& spec, const ShaftSlicing& slicing);

// The passes; `hdr` ends with the shafts, clamped and counted into `stats`.
// With layout.tree_entries the trees are made from `shadow_minmax`
// (epipolar_minmax_pass of in.shadow_map), or without it from one made here.
ShaftResult shafts_epipolar_pass(Graph& g, const SliceInputs& in,
                                 std::optional<ImageHandle> cloud_density,
                                 const EpipolarLayout& layout, ImageHandle hdr, ImageHandle stats,
                                 std::optional<ImageHandle> shadow_minmax = std::nullopt);

}  // namespace shafts
