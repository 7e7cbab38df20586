#version 450
// Step 5's view of step 3's depth (passes/shafts.h, shafts_ray_end_pass): the
// distance along each pixel's view ray to the surface the terrain pass drew
// there, from its reverse-Z depth, or -1 where it drew nothing (the sky: the
// ray never ends on a surface). Runs right after the terrain pass, before the
// sky pass uses the depth as a read-only attachment.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D depth_image;
layout(set = 0, binding = 2, r32f) uniform writeonly image2D ray_end;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(ray_end)))) return;
  float depth = texelFetch(depth_image, p, 0).r;
  float t = -1.0;
  if (depth > 0.0) {
    vec2 ndc = (vec2(p) + 0.5) / frame.output_.xy * 2.0 - 1.0;
    vec4 q = frame.inv_view_proj * vec4(ndc, depth, 1.0);
    t = length(q.xyz / q.w);
  }
  imageStore(ray_end, p, vec4(t, 0.0, 0.0, 0.0));
}
