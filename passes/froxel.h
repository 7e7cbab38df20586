// Shafts by froxels (beyond the paper; the volumetric fog of Wronski 2014,
// SIGGRAPH course "Volumetric fog", and Hillaire 2015, Frostbite's
// "Physically based and unified volumetric rendering"): what current engines
// do instead of sampling slices. A frustum-aligned grid of cells ("froxels")
// holds the single scattering the shadows remove, sampled per cell from the
// terrain's shadow map (V) and the clouds' attenuation buffer (G_p), with
// the cloud density in the cells' extinction; a second pass integrates every
// column front to back; a third takes, per pixel, one filtered fetch of the
// integrated grid at the pixel's ray end (terrain: its depth; sky: the far
// end) out of the unshadowed buffer, then clamps and counts like every
// method. Three compute passes and five 3D images, all in the render graph:
//   shafts_froxel_scatter    cells: missing Rayleigh, missing Mie (no phase), optical depth
//   shafts_froxel_integrate  nodes: the accumulated missing Rayleigh and Mie, per metre
//   shafts_froxel_apply      hdr - missing, clamped, counted
// The grid holds what the shadows REMOVE, not the lit in-scattering itself
// (which Frostbite's grid holds): the buffer already has the unshadowed
// scattering of the sky and terrain passes, and taking out only the shadowed
// part leaves every unshadowed pixel exactly as those passes made it (the
// subtract methods and the ray march do the same; the full-volume baseline,
// which adds the lit part, has to take out the unshadowed part first).
// Layout: glsl/froxel.glsl; shaders glsl/froxel_*.
#pragma once
#include <cstdint>

#include "passes/shafts.h"

namespace shafts {

// The grid's cells across the screen are kFroxelTile x kFroxelTile pixels
// (nodes at the screen's edges), and each cell is sampled at kFroxelSamples
// midpoints; measured choices at passes/froxel.cpp.
constexpr uint32_t kFroxelTile = 8;
constexpr uint32_t kFroxelSamples = 2;

struct FroxelGrid {
  uint32_t width = 0, height = 0;  // nodes across x and y
  uint32_t depth = 0;              // cells along each ray (FrameSpec::froxel_depth)
  uint32_t samples = kFroxelSamples;
  double far = 1;  // the last node's distance (m)
};

// The grid for `spec`: its nodes across the output and, along each ray, out
// to the farthest point of the shielded volume's bound inside the view volume
// (from the frame's `slicing`, passes/shaft_slicing.h): beyond it no shadow
// is possible, so nothing is missing there.
FroxelGrid froxel_grid(const FrameSpec& spec, const ShaftSlicing& slicing);

// The three passes; `hdr` ends with the shafts, clamped and counted into `stats`.
ShaftResult shafts_froxel_pass(Graph& g, const SliceInputs& in,
                               std::optional<ImageHandle> cloud_density, const FroxelGrid& grid,
                               ImageHandle hdr, ImageHandle stats);

}  // namespace shafts
