// The reference for every shafts error figure: per-pixel ray
// marching in a compute pass, fp32, with the real altitude-varying
// densities, the shadow map for terrain visibility and, for the clouds, a
// march toward the sun through the density texture (not the attenuation
// buffer). It replaces the subtraction: the buffer ends as hdr - missing,
// clamped at zero and counted. No slices, no constant density, no CPU bound:
// glsl/raymarch.comp has the method.
//
// Convergence: doubling `steps` (and with it the cloud march's) changes the
// image by less than 0.1% relative RMSE at FrameSpec's default 512 steps
// (tests/shafts_test.cpp, ShaftReferenceConvergence: measured 0.007% on
// valley, 0.07% on cumulus, 512 against 1024).
//
// lavapipe caveat, measured: llvmpipe ends the loops of a shader invocation
// after 65535 iterations IN ALL (gallivm's loop limiter, counted across every
// loop the invocation runs, nested ones included), silently. The cloud march
// is a loop inside the view march, so it takes eight samples per iteration,
// and with clouds `steps` is limited to kMaxCloudReferenceSteps (at 2048 steps
// the limit cut the march short and the image changed by 8%).
#pragma once
#include <optional>

#include "passes/shafts.h"

namespace shafts {

// `steps` equal steps across the part of each ray where a shadow is possible
// (and steps / 4 before it for g_view); the cloud march takes steps / 8
// (at least 16).
constexpr uint32_t kMaxCloudReferenceSteps = 1536;

ShaftResult shafts_raymarch_pass(Graph& g, const SliceInputs& in,
                                 std::optional<ImageHandle> cloud_density, ImageHandle hdr,
                                 ImageHandle stats, uint32_t steps);

}  // namespace shafts
