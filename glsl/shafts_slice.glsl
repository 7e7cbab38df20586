// The per-slice push constants of the slice passes (passes/shafts.cpp,
// draw_slices): struct SlicePush of shared_types.h, which C++ fills, as `pc`.
#ifndef SHAFTS_SLICE_GLSL
#define SHAFTS_SLICE_GLSL

#include "shared_types.h"

layout(push_constant, std430) uniform SlicePushBlock { SlicePush pc; };

#endif
