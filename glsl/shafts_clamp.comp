#version 450
// Paper §5, the end of `subtract` (RGBA16F) and `fullvolume`: the slices
// blended straight into the offscreen buffer; clamp what went below zero and
// count it (shafts_stats.glsl).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0, rgba16f) uniform image2D hdr;
layout(set = 0, binding = 1, r32f) uniform writeonly image2D shaft_stats;
#include "shafts_stats.glsl"

void main() {
  shaft_stats_begin();
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (all(lessThan(p, imageSize(hdr)))) {
    vec4 c = imageLoad(hdr, p);
    vec3 clamped = shaft_clamp(c.rgb);
    if (clamped != c.rgb) imageStore(hdr, p, vec4(clamped, c.a));
  }
  shaft_stats_end();
}
