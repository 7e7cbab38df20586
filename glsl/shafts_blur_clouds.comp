#version 450
// The shafts' depth-aware blur (passes/shafts_blur.h): the body is
// shafts_blur_body.glsl; an RGBA16F sum, with clouds.
#define SHAFTS_BLUR_FORMAT rgba16f
#define SHAFTS_BLUR_CLOUDS 1
#extension GL_GOOGLE_include_directive : require
#include "shafts_blur_body.glsl"
