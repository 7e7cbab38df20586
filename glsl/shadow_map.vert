#version 450
// Paper Fig. 1 steps 2-3: "the shadow map, which stores the depth from the
// light source" (of the terrain). Depth only; the fragment stage is empty.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(location = 0) in vec3 position;  // world, metres
layout(location = 1) in vec3 normal;

void main() {
  gl_Position = frame.light_view_proj * vec4(position - frame.camera_position, 1.0);
}
