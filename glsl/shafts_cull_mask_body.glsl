// The shaft slices' cull mask (passes/shafts_cull.h), its last step, one
// full-screen triangle: each pixel's depth and stencil say which slabs its
// slices may shade. Slice k draws at depth (k + 0.5) / SHAFTS_CULL_DEPTH_SCALE
// (shafts_slice.vert) and passes where
//   depth test  LESS_OR_EQUAL: k <= k_last, the last slab of the tile's
//               shadowed range that begins in front of this pixel's ray end;
//   stencil test GREATER_OR_EQUAL (reference k / q): k >= k_first, the first
//               (SHAFTS_CULL_STENCIL; without VK_EXT_shader_stencil_export
//               only the depth bound is kept).
// A pixel with nothing to shade gets depth 0, below every slice.
// The wrappers shafts_cull_mask.frag / shafts_cull_mask_depth.frag define
// SHAFTS_CULL_STENCIL and include this file.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "view.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D ray_end;  // shafts_ray_end.comp
layout(set = 0, binding = 2) uniform usampler2D ranges;  // shafts_cull_ranges.comp
layout(push_constant, std430) uniform CullPushBlock { ShaftCullPush pc; };

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  uvec2 range = texelFetch(ranges, px / SHAFTS_CULL_TILE, 0).rg;
  // The slice fragment's own ray (shafts_slice_body.glsl): the same pixel
  // centre, so the same direction.
  vec2 ndc = gl_FragCoord.xy / frame.output_size * 2.0 - 1.0;
  vec3 dir = perspective_direction(frame, ndc);
  float c = dot(frame.shaft_normal, dir);
  float t_end = texelFetch(ray_end, px, 0).r;
  // The last slab whose near face lies in front of the ray's end: D_k =
  // bound_min + k slab < t_end c. Rounded up by 1e-4 of the distance, so
  // float rounding keeps a slab rather than drops it.
  float x = (t_end * c * (1.0 + 1e-4) - pc.bound_min) / pc.slab;
  int k_end = int(floor(min(x, float(pc.slice_count))));
  int last = min(int(range.g), min(k_end, int(pc.slice_count) - 1));
  bool none = !(c > 1e-4) || t_end <= 0.0 || last < 0 || int(range.r) > last;
  gl_FragDepth = none ? 0.0 : (float(last) + 0.5) / SHAFTS_CULL_DEPTH_SCALE;
#if SHAFTS_CULL_STENCIL
  gl_FragStencilRefARB = none ? 255 : min(int(range.r / pc.stencil_step), 255);
#endif
}
