// Paper Fig. 1 step 6: "the image is copied from the offscreen buffer to the
// frame buffer". The RGBA16F offscreen image is exported as it is (linear
// radiance, for EXR), and this pass makes the 8-bit display copy (exposure,
// ACES tonemap, sRGB: glsl/tonemap.glsl, the same function as the CPU's PNG
// writer).
#pragma once
#include "engine/graph/graph.h"

namespace shafts {

ImageHandle output_pass(Graph& g, ImageHandle hdr, ImageHandle ldr);

}  // namespace shafts
