#version 450
// Paper Fig. 1 step 2: the heightmap terrain. Positions go camera-relative
// before the projection (planet-scale coordinates keep their precision).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 0) out vec3 rel_position;  // world - camera
layout(location = 1) out vec3 world_normal;

void main() {
  rel_position = position - frame.camera_position;
  world_normal = normal;
  gl_Position = frame.view_proj * vec4(rel_position, 1.0);
}
