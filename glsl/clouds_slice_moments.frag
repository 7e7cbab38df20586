#version 450
// Paper §4.2 (Fig. 1 step 4b): one eye-view slice of the cloud, also summing
// the view optical-depth moments the shafts read (cloud_view_moments.glsl);
// the body is clouds_slice_body.glsl.
#define CLOUDS_VIEW_MOMENTS 1
#extension GL_GOOGLE_include_directive : require
#include "clouds_slice_body.glsl"
