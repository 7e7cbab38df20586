#version 450
// The froxel method's cells (terrain and clouds); the body is froxel_scatter.glsl.
#define SHAFTS_CLOUDS 1
#extension GL_GOOGLE_include_directive : require
#include "froxel_scatter.glsl"
