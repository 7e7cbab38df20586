#version 450
// The epipolar method's min/max trees (epipolar_tree.glsl): one thread per
// line rectifies the shadow map along its row (each entry the (min, max) of
// the block min/max map, epipolar_minmax.comp, over the filter's footprint
// of its segment, the white border's 1 where the footprint leaves the map)
// and builds the row's tree as it goes: a stack of the last node of every
// level, so each entry is read once and every node written once.
// One thread per line rather than per entry: the rows are short (a few
// hundred entries) and the tree needs the entries in order.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = 64) in;  // the lines along x, lavapipe's SIMD lanes
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2DShadow shadow_map;  // for its size
layout(set = 0, binding = 2) uniform sampler2D minmax;            // epipolar_minmax.comp
layout(set = 0, binding = 3, rg32f) uniform writeonly image2D tree;
layout(push_constant, std430) uniform EpipolarPushBlock { EpipolarPush pc; };  // shared_types.h
#include "shafts_common.glsl"
#include "epipolar.glsl"
#include "epipolar_tree.glsl"

// Entry k of the row from `o` along `a`: every texel a 2x2 filter tap reads
// for a point of the segment [k, k + 1] pc.tree_spacing (its taps are
// floor(p - 0.5) and one more, per axis), widened by the margin.
vec2 row_entry(vec2 o, vec2 a, uint k, ivec2 size) {
  vec2 p0 = o + a * (float(k) * pc.tree_spacing);
  vec2 p1 = o + a * (float(k + 1u) * pc.tree_spacing);
  ivec2 lo = ivec2(floor(min(p0, p1) - 0.5 - kEpipolarTreeMargin));
  ivec2 hi = ivec2(floor(max(p0, p1) - 0.5 + kEpipolarTreeMargin)) + 1;
  vec2 m = vec2(1.0, 0.0);
  // Taps outside the map read the white border: depth 1, lit for every ray
  // (whose reference depth is clamped to 1).
  if (any(lessThan(lo, ivec2(0))) || any(greaterThanEqual(hi, size))) m = vec2(1.0);
  // The block min/max map's blocks are pc.tree_spacing texels wide.
  ivec2 b_lo = ivec2(floor(vec2(max(lo, ivec2(0))) / pc.tree_spacing));
  ivec2 b_hi = ivec2(floor(vec2(min(hi, size - 1)) / pc.tree_spacing));
  for (int y = b_lo.y; y <= b_hi.y; ++y)
    for (int x = b_lo.x; x <= b_hi.x; ++x) {
      vec2 b = texelFetch(minmax, ivec2(x, y), 0).rg;
      m = vec2(min(m.x, b.x), max(m.y, b.y));
    }
  return m;
}

void main() {
  uint l = gl_GlobalInvocationID.x;
  if (l >= pc.lines) return;
  ivec2 size = textureSize(shadow_map, 0);
  vec2 o, a;
  bool row = epipolar_row(l, vec2(size), o, a);
  vec2 stack[16];  // the last node of each level below the current (kEpipolarMaxTreeEntries)
  for (uint k = 0u; k < pc.tree_entries; ++k) {
    // An invalid line's entries say nothing (no march reads them).
    vec2 v = row ? row_entry(o, a, k, size) : vec2(0.0, 1.0);
    imageStore(tree, ivec2(l, epipolar_tree_y(0u, k)), vec4(v, 0.0, 0.0));
    uint j = 0u, n = k;
    while ((n & 1u) == 1u) {  // node n closes its parent: merge with its left sibling
      v = vec2(min(stack[j].x, v.x), max(stack[j].y, v.y));
      ++j;
      n >>= 1u;
      imageStore(tree, ivec2(l, epipolar_tree_y(j, n)), vec4(v, 0.0, 0.0));
    }
    stack[j] = v;
  }
}
