#version 450
// The epipolar method's sample march (terrain and clouds, classified by the min/max trees); the body is epipolar_march_body.glsl.
#define SHAFTS_CLOUDS 1
#define SHAFTS_EPIPOLAR_TREES 1
#extension GL_GOOGLE_include_directive : require
#include "epipolar_march_body.glsl"
