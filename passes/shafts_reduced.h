// Reduced-resolution shafts (FrameSpec::shaft_scale < 1; `--shaft-scale`):
// the subtract methods' slices drawn at S times the output's width and
// height, so they shade S^2 of the fragments, and their shielded sum brought
// back to full resolution by a depth-aware upsample before it is subtracted.
//   shafts_ray_end_reduce  the reduced ray ends: each texel the FARTHEST end
//                          of the full-resolution pixels it covers (r; a
//                          texel's slices then reach behind all of them: no
//                          shadow in front of any is lost) and the nearest (g)
//   shafts_subtract(32)    the slices, as at full scale, into a reduced sum
//                          whose alpha holds the green of the part beyond the
//                          nearest end (no depth attachment: the terrain's
//                          depth is full size; the slices cut themselves at
//                          the ray's end)
//   shafts_upsample        joint bilateral upsample guided by the full and
//                          reduced ray ends (nearest-depth where no texel's
//                          range of ends is near the pixel's), each texel's
//                          sum less the part beyond the pixel's own end, then
//                          hdr - sum, clamp and count, as shafts_resolve does
//                          (glsl/shafts_upsample.comp)
// Only `subtract` and `subtract32` (shaft_scale_problem says why the others
// refuse a reduced scale). Measured cost and error: passes/README.md, "Shafts at a
// reduced resolution".
#pragma once
#include <memory>
#include <vector>

#include "passes/shafts.h"

namespace shafts {

// `in` as the full-scale slices take it (its ray_end at full resolution); the
// sum in `accum_format` (RGBA16F or RGBA32F) at `scale` (0 < scale < 1) of
// the output, upsampled, taken off `hdr`, clamped and counted into `stats`.
ShaftResult shafts_subtract_reduced_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                         ImageHandle stats, VkFormat accum_format, float scale,
                                         std::shared_ptr<const std::vector<SlicePolygon>> slices);

}  // namespace shafts
