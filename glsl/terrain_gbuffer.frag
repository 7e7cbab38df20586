#version 450
// Paper Fig. 1 step 2, first half: the terrain rasterised into its surface
// buffers, shaded afterwards once per pixel by terrain.frag /
// terrain_clouds.frag (terrain.frag; passes/terrain.h says why).
// Everything the shading needs from the triangle is written here exactly
// (fp32), so the shaded image is the one a forward pass gives:
//   terrain_surface: the camera-relative position, and max(n.l, 0) with the
//                    interpolated normal (its only use);
//   terrain_face:    cross(dFdx, dFdy) of the position: the receiver plane of
//                    the surface shadows, from this triangle's quad.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(location = 0) in vec3 rel_position;
layout(location = 1) in vec3 world_normal;
layout(location = 0) out vec4 out_surface;
layout(location = 1) out vec4 out_face;

void main() {
  vec3 n = normalize(world_normal);
  out_surface = vec4(rel_position, max(dot(n, frame.sun_dir), 0.0));
  out_face = vec4(cross(dFdx(rel_position), dFdy(rel_position)), 0.0);
}
