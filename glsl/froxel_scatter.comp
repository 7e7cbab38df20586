#version 450
// The froxel method's cells (terrain only); the body is froxel_scatter.glsl.
#define SHAFTS_CLOUDS 0
#extension GL_GOOGLE_include_directive : require
#include "froxel_scatter.glsl"
