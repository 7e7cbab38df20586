#version 450
// Paper Fig. 1 steps 2-3: the terrain in a frame with clouds, their shadows
// (G_p from the attenuation buffer) on its surface. The body is
// terrain_body.glsl.
#define SHAFTS_TERRAIN_CLOUDS 1
#extension GL_GOOGLE_include_directive : require
#include "terrain_body.glsl"
