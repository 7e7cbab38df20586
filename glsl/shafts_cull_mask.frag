#version 450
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
// Without clouds the pixel's own ends of that range are then refined: while
// the last (or first) slab's sample point is lit for certain, it is dropped
// (up to kRefine from each end). The tiles' ranges are loose at the ray's
// end above lit ground (there the 2 x 2 filter's footprint always reaches a
// terrain texel as near the sun as the point), and along shadow edges
// across a tile. "For certain" allows for the slice fragment computing the
// same point in another shader: the depth is compared with a margin, and a
// point within 1e-3 texel of a texel boundary is kept.
// Variants (cmake/shader_variants.cmake): shafts_cull_mask.frag
// (SHAFTS_CULL_STENCIL 1) and shafts_cull_mask_depth.frag (0).
#if SHAFTS_CULL_STENCIL
#extension GL_ARB_shader_stencil_export : require
#endif
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "view.glsl"
#include "shafts_interleave.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D ray_end;  // shafts_ray_end.comp
layout(set = 0, binding = 2) uniform usampler2D ranges;  // shafts_cull_ranges.comp
layout(set = 0, binding = 3) uniform sampler2D shadow_map;  // its depth (no compare)
layout(push_constant, std430) uniform CullPushBlock { ShaftCullPush pc; };

const int kRefine = 4;

// Whether slab k's sample on this pixel's ray (shafts_slice.frag: the
// middle of the slab's part in front of the ray end, or the pixel's offset
// into it, shafts_interleave.glsl) is lit by the terrain for certain.
bool surely_lit(vec3 dir, float c, int k, float t_end) {
  if (frame.shaft_occluder != SHAFTS_OCCLUDER_TERRAIN) return true;
  float dt = pc.slab / c;
  float tk = (pc.bound_min + (float(k) + 0.5) * pc.slab) / c;
  float t0 = max(tk - 0.5 * dt, 0.0), t1 = min(tk + 0.5 * dt, t_end);
  if (!(t1 > t0 + 1e-4 * dt)) return false;  // at the ray's end: let the fragment decide
  float t = shaft_slab_sample(t0, t1, ivec2(gl_FragCoord.xy), pc.slice_offsets);
  vec3 p = (frame.light_view_proj * vec4(dir * t, 1.0)).xyz;
  vec2 size = vec2(textureSize(shadow_map, 0));
  vec2 f = (p.xy * 0.5 + 0.5) * size - 0.5;
  vec2 i0 = floor(f), w = f - i0;
  if (any(lessThan(w, vec2(1e-3))) || any(greaterThan(w, vec2(1.0 - 1e-3)))) return false;
  if (any(lessThan(i0, vec2(0.0))) || any(greaterThan(i0 + 1.0, size - 1.0))) return false;
  ivec2 i = ivec2(i0);
  float m = min(min(texelFetch(shadow_map, i, 0).r, texelFetch(shadow_map, i + ivec2(1, 0), 0).r),
                min(texelFetch(shadow_map, i + ivec2(0, 1), 0).r,
                    texelFetch(shadow_map, i + ivec2(1, 1), 0).r));
  return m >= min(p.z, 1.0) + 1e-5;
}

void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  uvec2 range = texelFetch(ranges, px / SHAFTS_CULL_TILE, 0).rg;
  // The slice fragment's own ray (shafts_slice.frag): the same pixel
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
  int first = int(range.r);
  bool none = !(c > 1e-4) || t_end <= 0.0 || last < 0 || first > last;
  if (!none && frame.cloud_slice_count == 0u) {
    for (int i = 0; i < kRefine && last >= first && surely_lit(dir, c, last, t_end); ++i) --last;
    for (int i = 0; i < kRefine && first <= last && surely_lit(dir, c, first, t_end); ++i) ++first;
    none = first > last;
  }
  gl_FragDepth = none ? 0.0 : (float(last) + 0.5) / SHAFTS_CULL_DEPTH_SCALE;
#if SHAFTS_CULL_STENCIL
  gl_FragStencilRefARB = none ? 255 : min(first / int(pc.stencil_step), 255);
#endif
}
