#version 450
// Where each pixel's view ray ends, for step 5 (passes/shafts.h,
// shafts_ray_end_pass): r = the distance along the ray to the surface the
// terrain pass drew there (from its reverse-Z depth), or, where it drew
// nothing, to the ground sphere if the ray meets it, else to where the ray
// leaves the top of the atmosphere (0 if it never enters it): the same ends
// the terrain pass and the sky dome integrate to. g = 1 on terrain, 0 on the
// sky. Runs right after the terrain pass, before the sky pass uses the depth
// as a read-only attachment.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "atmosphere.glsl"
#include "view.glsl"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D depth_image;
layout(set = 0, binding = 2, rg32f) uniform writeonly image2D ray_end;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(ray_end)))) return;
  float depth = texelFetch(depth_image, p, 0).r;
  vec2 ndc = (vec2(p) + 0.5) / frame.output_size * 2.0 - 1.0;
  vec2 end;
  if (depth > 0.0) {
    vec4 q = frame.inv_view_proj * vec4(ndc, depth, 1.0);
    end = vec2(length(q.xyz / q.w), 1.0);
  } else {
    vec3 dir;
    view_direction(frame, ndc, dir);
    float R = frame.atmo.ground_radius, h0 = max(frame.camera_altitude, 0.0);
    float mu = dot(dir, frame.up);
    float tg = distance_to_ground(R, h0, mu);
    end = vec2(tg >= 0.0 ? tg : distance_to_top_sphere(R, frame.atmo.top_radius, h0, mu), 0.0);
  }
  imageStore(ray_end, p, vec4(end, 0.0, 0.0));
}
