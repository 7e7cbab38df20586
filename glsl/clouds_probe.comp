#version 450
// Test probe for the clouds' public GLSL interface (tests/clouds_test.cpp):
// evaluates cloud_transmittance_to_sun (glsl/cloud_attenuation.glsl), as the
// shafts pass will, at camera-relative points given in a storage buffer, and
// writes G_p back over them. Not part of any frame.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "cloud_attenuation.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2DArray attenuation;
layout(set = 0, binding = 2) buffer Points { vec4 points[]; };  // xyz rel in, rgb G_p out

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= uint(points.length())) return;
  points[i] = vec4(cloud_transmittance_to_sun(attenuation, frame, points[i].xyz), 1.0);
}
