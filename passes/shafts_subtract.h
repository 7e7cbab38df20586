// Paper §5, eq. 7: the subtract method, the paper's contribution. The sky,
// terrain and clouds already hold the unshadowed scattering; each sampling
// slice (passes/shafts.h: across the shielded volume only) removes
//   I_sh(t_k) = (1 - G_p(t_k) V(t_k)) I_v(t_k) Delta t_k
// from it, with I_v at a constant density (glsl/shafts_common.glsl).
//
// Precision: three ways to take the slices off the buffer.
// - `subtract` (the default; RGBA16F, the paper's precision): the slices are
//   summed from zero (ADD) in their own RGBA16F image, `shafts_shielded`,
//   and the sum is taken off the buffer once, in fp32, by the resolve
//   (glsl/shafts_resolve.comp). Each add rounds against the running shielded
//   sum, not against the whole pixel, so a pixel's rounding error is a few
//   fp16 ulps of what the shadows remove. On the wall at n = 256 that is a
//   relative L1 of 0.016 against subtract32's 0.0047 (lavapipe, whose fp16
//   blending rounds toward zero, so the error is a bias of -0.013; a device
//   that rounds to nearest should do better: ShaftPrecisionOfFp16AndFp32Blending
//   prints which rounding the device does).
// - `subtract32`: the same with the sum in RGBA32F (`shafts_accum`).
// - `subtract_inplace`: the paper's blending taken literally, every slice
//   REVERSE_SUBTRACT straight into the RGBA16F offscreen buffer. Each slice
//   then rounds to fp16's 11 bits against the (large) unshadowed value: a
//   slice smaller than half an ulp of the pixel is lost entirely, and the
//   losses grow with n. On the wall's closed form (tests/shafts_test.cpp,
//   96x72) its relative L1 error was 0.097 / 0.038 / 0.137 at n = 16 / 64 /
//   256 where subtract32 had 0.0047 at n = 256: the reason `subtract` sums
//   in an image of its own. Kept to measure the effect.
// All three then clamp at zero and count the clamped pixels.
#pragma once
#include <memory>
#include <vector>

#include "passes/shafts.h"

namespace shafts {

// The slices summed in an accumulator of `accum_format` (RGBA16F for
// `subtract`, RGBA32F for `subtract32`), then hdr - sum in fp32, clamped and
// counted into `stats`.
ShaftResult shafts_subtract_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                 ImageHandle stats, VkFormat accum_format,
                                 std::shared_ptr<const std::vector<SlicePolygon>> slices);

// The subtract methods' slice pass alone: the slices summed from zero (ADD)
// into a new image `name` of `accum_format` (RGBA16F or RGBA32F) and `extent`,
// returned; shafts_subtract_pass and the reduced-scale pass
// (passes/shafts_reduced.h) take it off the buffer each their own way.
ImageHandle shafts_shielded_sum_pass(Graph& g, const SliceInputs& in, const char* name,
                                     VkFormat accum_format, ImageExtent extent,
                                     std::shared_ptr<const std::vector<SlicePolygon>> slices);

// The slices, REVERSE_SUBTRACT into `hdr` (RGBA16F). Clamp afterwards.
ImageHandle shafts_subtract_inplace_pass(Graph& g, const SliceInputs& in, ImageHandle hdr,
                                         std::shared_ptr<const std::vector<SlicePolygon>> slices);

}  // namespace shafts
