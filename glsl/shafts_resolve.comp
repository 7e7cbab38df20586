#version 450
// Paper §5, the end of `subtract` and `subtract32`: the shielded sum of eq. 7
// was accumulated from zero by additive blending (shafts_shielded, RGBA16F,
// or shafts_accum, RGBA32F: passes/shafts_subtract.h); subtract it from the
// offscreen buffer once, in fp32, then clamp and count (shafts_stats.glsl).
// Only the final difference is rounded to fp16.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler2D accum;
layout(set = 0, binding = 1, rgba16f) uniform image2D hdr;
layout(set = 0, binding = 2, r32f) uniform writeonly image2D shaft_stats;
#include "shafts_stats.glsl"

void main() {
  shaft_stats_begin();
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (all(lessThan(p, imageSize(hdr)))) {
    vec4 c = imageLoad(hdr, p);
    vec3 shielded = texelFetch(accum, p, 0).rgb;
    imageStore(hdr, p, vec4(shaft_clamp(c.rgb - shielded), c.a));
  }
  shaft_stats_end();
}
