#version 450
// The epipolar method's min/max trees (passes/epipolar.h), their first step:
// the shadow map's depth-from-the-sun reduced over blocks of block^2 texels
// (kEpipolarTreeBlock), each texel the block's (min, max). Made
// from the shadow map alone, so kept with it across camera moves
// (engine/frame/frame.cpp); the rows of epipolar_tree.comp then read a few
// of these per entry instead of every shadow-map texel along their line.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler2D shadow_map;  // its depth, nearest
layout(set = 0, binding = 1, rg32f) uniform writeonly image2D minmax;
layout(push_constant, std430) uniform MinMaxPush { int block; };  // kEpipolarTreeBlock

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(minmax)))) return;
  ivec2 size = textureSize(shadow_map, 0);
  ivec2 lo = p * block;
  ivec2 hi = min(lo + block, size);
  vec2 m = vec2(1.0, 0.0);
  for (int y = lo.y; y < hi.y; ++y)
    for (int x = lo.x; x < hi.x; ++x) {
      float d = texelFetch(shadow_map, ivec2(x, y), 0).r;
      m = vec2(min(m.x, d), max(m.y, d));
    }
  imageStore(minmax, p, vec4(m, 0.0, 0.0));
}
