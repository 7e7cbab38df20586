// Paper §5, eq. 7: the subtract method, the paper's contribution. The sky,
// terrain and clouds already hold the unshadowed scattering; each sampling
// slice (passes/shafts.h: across the shielded volume only) removes
//   I_sh(t_k) = (1 - G_p(t_k) V(t_k)) I_v(t_k) Delta t_k
// from it, with I_v at a constant density (glsl/shafts_common.glsl).
//
// Precision (issue 5 §3). `subtract` is the paper's RGBA16F path: every
// slice is blended with REVERSE_SUBTRACT straight into the offscreen buffer,
// so each subtraction rounds to fp16's 11 bits against the (large) unshadowed
// value, and the small remainders of a deep shadow lose their digits.
// `subtract32` sums the slices in an RGBA32F accumulator (ADD), then takes
// the sum off the buffer once in fp32 (glsl/shafts_resolve.comp): only the
// final difference is rounded to fp16. Both then clamp at zero and count.
#pragma once
#include <memory>
#include <vector>

#include "passes/shafts.h"

namespace shafts {

// The slices, REVERSE_SUBTRACT into `hdr` (RGBA16F). Clamp afterwards.
ImageHandle shafts_subtract_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                 std::shared_ptr<const std::vector<SlicePolygon>> slices);

// The slices summed in fp32 (shafts_accum, RGBA32F), then hdr - sum, clamped
// and counted into `stats`.
ImageHandle shafts_subtract32_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                   ImageHandle& stats,
                                   std::shared_ptr<const std::vector<SlicePolygon>> slices);

}  // namespace shafts
