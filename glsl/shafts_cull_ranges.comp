#version 450
// The cull mask's shadowed ranges, terrain only (shafts_cull_ranges.glsl).
#define SHAFTS_CULL_CLOUDS 0
#extension GL_GOOGLE_include_directive : require
#include "shafts_cull_ranges.glsl"
