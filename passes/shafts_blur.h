// Beyond the paper (§5 samples each slab at its middle): the depth-aware
// blur that goes with interleaved slice offsets (FrameSpec::slice_offsets,
// glsl/shafts_interleave.glsl). The subtract methods' slices are summed into
// their shielded sum (passes/shafts_subtract.h) with each pixel sampling its
// slabs at its own offset from a fixed 4 x 4 pattern; this pass blurs that
// sum, the shafts only, before it is taken off the buffer:
//   shafts_blur_x  the sum blurred along x (taps -2 .. 2: 1/2, 1, 1, 1, 1/2,
//                  so each column of the pattern weighs a quarter);
//   <name>         then along y: each of the 16 offsets weighs a sixteenth.
// Taps are weighted down where their ray end leaves the surface the pixel's
// ray ends on, and with clouds where the clouds' view transmittance differs
// (glsl/shafts_blur.comp), so the shafts do not bleed across
// silhouettes. The images are the sum's format (RGBA16F for subtract,
// RGBA32F for subtract32) and size. Full scale only (passes/shafts.cpp says
// why a reduced shaft scale keeps the midpoints).
//
// Why (passes/README.md, "Interleaved slice offsets"; tests/shafts_test.cpp,
// ShaftInterleavedSlices*): with the blur, 32 interleaved slices are nearer
// the converged reference than 83 at the slabs' midpoints.
#pragma once
#include <optional>

#include "engine/graph/graph.h"

namespace shafts {

// `sum` blurred into a new image `name`; `ray_end` of sum's size (r: each
// pixel's ray end), `cloud_view_moments` with clouds.
ImageHandle shafts_blur_pass(Graph& g, ImageHandle sum, ImageHandle ray_end,
                             std::optional<ImageHandle> cloud_view_moments, const char* name);

}  // namespace shafts
