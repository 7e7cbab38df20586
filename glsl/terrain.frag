#version 450
// Paper Fig. 1 steps 2-3: the terrain in a frame without clouds.
// The body is terrain_body.glsl.
#define SHAFTS_TERRAIN_CLOUDS 0
#extension GL_GOOGLE_include_directive : require
#include "terrain_body.glsl"
