#version 450
// The shafts' depth-aware blur (passes/shafts_blur.h): the body is
// shafts_blur_body.glsl; an RGBA32F sum.
#define SHAFTS_BLUR_FORMAT rgba32f
#define SHAFTS_BLUR_CLOUDS 0
#extension GL_GOOGLE_include_directive : require
#include "shafts_blur_body.glsl"
