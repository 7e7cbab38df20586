#version 450
// The cull mask's shadowed ranges, terrain and clouds (shafts_cull_ranges.glsl).
#define SHAFTS_CULL_CLOUDS 1
#extension GL_GOOGLE_include_directive : require
#include "shafts_cull_ranges.glsl"
