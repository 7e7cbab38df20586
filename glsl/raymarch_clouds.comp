#version 450
// The per-pixel ray-march reference of the shafts (terrain and clouds); the body is
// shafts_raymarch.glsl.
#define SHAFTS_CLOUDS 1
#extension GL_GOOGLE_include_directive : require
#include "shafts_raymarch.glsl"
