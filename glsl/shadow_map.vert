#version 450
// Paper Fig. 1 steps 2-3: "the shadow map, which stores the depth from the
// light source" (of the terrain). Depth only; the fragment stage is empty.
// Drawn relative to the scene's anchor, not the camera: the map's contents do
// not depend on the camera, so it is kept across frames.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(push_constant, std430) uniform ShadowMapPushBlock { ShadowMapPush pc; };
layout(location = 0) in vec3 position;  // world, metres
layout(location = 1) in vec3 normal;

void main() {
  gl_Position = pc.light_from_anchor * vec4(position - pc.anchor, 1.0);
}
