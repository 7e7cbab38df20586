#version 450
// Paper §4.2's clouds in a fisheye view, per-pixel ray march, in a frame
// without terrain; the body is clouds_march_body.glsl.
#define CLOUDS_MARCH_DEPTH 0
#extension GL_GOOGLE_include_directive : require
#include "clouds_march_body.glsl"
