#version 450
// The epipolar method's interpolation along each line (passes/epipolar.h):
// every sample (x: line, y: sample) takes, linearly in its index, what its two sources (the
// nearest marched samples either side, epipolar_refine.comp) hold; a marched
// sample keeps its own.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler2D epipolar_sources;  // epipolar_refine.comp
layout(set = 0, binding = 1) uniform sampler2D march_rayleigh;    // epipolar_march.comp
layout(set = 0, binding = 2) uniform sampler2D march_mie;
layout(set = 0, binding = 3, rgba32f) uniform writeonly image2D epipolar_rayleigh;
layout(set = 0, binding = 4, rgba32f) uniform writeonly image2D epipolar_mie;
layout(push_constant, std430) uniform EpipolarPushBlock { EpipolarPush pc; };  // shared_types.h

void main() {
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);  // (line, sample)
  if (id.x >= int(pc.lines) || id.y >= int(pc.samples)) return;
  vec2 src = texelFetch(epipolar_sources, id, 0).rg;
  ivec2 a = ivec2(id.x, int(src.x)), b = ivec2(id.x, int(src.y));
  float w = src.y > src.x ? (float(id.y) - src.x) / (src.y - src.x) : 0.0;
  vec3 r = mix(texelFetch(march_rayleigh, a, 0).rgb, texelFetch(march_rayleigh, b, 0).rgb, w);
  vec3 m = mix(texelFetch(march_mie, a, 0).rgb, texelFetch(march_mie, b, 0).rgb, w);
  imageStore(epipolar_rayleigh, id, vec4(r, 0.0));
  imageStore(epipolar_mie, id, vec4(m, 0.0));
}
