#version 450
// The shaft slices' cull mask (passes/shafts_cull.h), its first step: a min
// map of the shadow map (or of the previous min map), each texel the
// smallest depth-from-the-sun of the SHAFTS_CULL_MIN_BLOCK^2 texels it
// covers. A point of light-space depth z over a footprint is lit for certain
// when z <= the footprint's min (the shadow compare is LESS_OR_EQUAL,
// engine/vk/device.cpp), so the ranges pass can rule a slab out with a few
// fetches instead of one per shadow-map texel.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler2D source;  // the shadow map's depth, or a min map
layout(set = 0, binding = 1, r32f) uniform writeonly image2D min_map;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(min_map)))) return;
  ivec2 size = textureSize(source, 0);
  ivec2 lo = p * SHAFTS_CULL_MIN_BLOCK;
  ivec2 hi = min(lo + SHAFTS_CULL_MIN_BLOCK, size);
  float m = 1.0;  // the cleared far end: nothing there shadows
  for (int y = lo.y; y < hi.y; ++y)
    for (int x = lo.x; x < hi.x; ++x) m = min(m, texelFetch(source, ivec2(x, y), 0).r);
  imageStore(min_map, p, vec4(m));
}
