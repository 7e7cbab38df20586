// The baseline the paper compares against (§5; Dobashi, Nishita and Yamamoto,
// Graphics Hardware 2002, the paper's [5]): sampling slices through the WHOLE
// view volume accumulating the shadowed scattering directly, with no
// subtraction, in the same orientation and with the same number of slices as
// the subtract method (passes/shafts.h). Every slice adds
//   G_p V I_v Delta t
// with I_v at the real density of the point (a constant density over the whole
// view volume, up to the top of the atmosphere, would be far off: that is the
// subtract method's own approximation, valid only over the shielded part).
// The slices are summed in fp32 (shafts_accum, RGBA32F, ADD) and the sum
// replaces the buffer's unshadowed in-scattering in one fp32 step
// (shafts_fullvolume_resolve.comp), then clamped and counted. Not in the
// RGBA16F buffer: this device's fp16 blending rounds toward zero, and summed
// there the baseline's error against the wall's closed form grew with n
// (+8% at 16 slices, +26% at 64, +95% at 256, equal slabs), which would
// measure rounding, not where the slices are.
#pragma once
#include <memory>
#include <vector>

#include "passes/shafts.h"

namespace shafts {

// The slices, then hdr - unshadowed in-scattering + their sum, clamped and
// counted into `stats`.
ShaftResult shafts_fullvolume_pass(Graph& g, const SliceInputs& in, SkyDome dome, ImageHandle hdr,
                                   ImageHandle stats,
                                   std::shared_ptr<const std::vector<SlicePolygon>> slices);

}  // namespace shafts
