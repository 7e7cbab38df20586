#version 450
// Paper §4.2 (Fig. 1 step 4b): one eye-view slice of the cloud; the body is
// clouds_slice_body.glsl.
#define CLOUDS_VIEW_MOMENTS 0
#extension GL_GOOGLE_include_directive : require
#include "clouds_slice_body.glsl"
