#version 450
// The shaft slices' cull mask (passes/shafts_cull.h), its second step: for
// each tile of SHAFTS_CULL_TILE^2 pixels, the first and last slab k whose
// part inside the tile's view rays may hold shadow (r = k_first, g = k_last;
// r > g: none). Conservative: a slab is ruled out only where every point
// the tile's slices could sample there is lit for certain.
//
// The region slab k samples in the tile is the tile's cone of rays between
// the planes D_k and D_k+1, cut at the tile's farthest ray end T. Its light-
// space bounding box is taken from the corner rays' points on both planes
// (the plane sections of a cone are the hulls of their corners), with the
// corner rays' points at T where T cuts the slab, widened by the sphere's
// bulge between corners. The light-space projection is affine (the sun is a
// directional light), so the box of the points is the box of the region.
// The slice fragment's shadow lookup (shaft_visibility, glsl/shafts_common.glsl)
// filters 2 x 2 texels around its point: the box is widened by one texel
// for it, and one more for rounding. The region may hold shadow only if its
// deepest point lies deeper than the footprint's shallowest texel (min map).
// With clouds (SHAFTS_CULL_CLOUDS, the variant shafts_cull_ranges_clouds.comp,
// cmake/shader_variants.cmake) it may
// also hold shadow where the clouds' transmittance G_p may be below 1: the
// same box in the attenuation buffer's sun view, beyond the box's sun-side
// face, over texels of its last layer (G through the whole box, which no
// point's G is above: G only falls along a sun ray) below 1.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "view.glsl"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D ray_end;      // shafts_ray_end.comp
layout(set = 0, binding = 2) uniform sampler2D shadow_map;   // its depth (no compare)
layout(set = 0, binding = 3) uniform sampler2D min_map1;     // 1 texel per 8^2 of the map
layout(set = 0, binding = 4) uniform sampler2D min_map2;     // 1 texel per 64^2
layout(set = 0, binding = 5, rg32ui) uniform writeonly uimage2D ranges;
layout(push_constant, std430) uniform CullPushBlock { ShaftCullPush pc; };
#if SHAFTS_CULL_CLOUDS
layout(set = 0, binding = 6) uniform sampler2DArray cloud_attenuation;

// Whether the clouds may shade a point of the region whose corner points
// are q[0..n): some texel of the last layer under their sun-view box (2 x 2
// filter and one more each side) below 1, on the far side of the box's sun
// face. Conservative where the footprint exceeds 8 x 8 texels.
bool clouds_may_shadow(vec3 q[12], int n, float margin) {
  vec2 lo = vec2(1e30), hi = vec2(-1e30);
  float d_min = 1e30;
  for (int i = 0; i < n; ++i) {
    vec2 uv = (frame.cloud_sun_view * vec4(q[i], 1.0)).xy;
    lo = min(lo, uv);
    hi = max(hi, uv);
    d_min = min(d_min, dot(q[i], frame.cloud_slice_normal));
  }
  if (d_min - margin >= frame.cloud_d_max) return false;  // all on the sun side of the box
  float A = float(textureSize(cloud_attenuation, 0).x);
  float m = margin * length(vec3(frame.cloud_sun_view[0].x, frame.cloud_sun_view[1].x,
                                 frame.cloud_sun_view[2].x)) +
            margin * length(vec3(frame.cloud_sun_view[0].y, frame.cloud_sun_view[1].y,
                                 frame.cloud_sun_view[2].y));
  lo -= m;
  hi += m;
  if (any(greaterThan(lo, vec2(1.0))) || any(lessThan(hi, vec2(0.0)))) return false;
  ivec2 tlo = max(ivec2(floor(lo * A - 0.5)) - 1, ivec2(0));
  ivec2 thi = min(ivec2(floor(hi * A - 0.5)) + 2, ivec2(A - 1.0));
  if (thi.x - tlo.x >= 8 || thi.y - tlo.y >= 8) return true;
  float layer = float(frame.cloud_slice_count) - 1.0;
  for (int y = tlo.y; y <= thi.y; ++y)
    for (int x = tlo.x; x <= thi.x; ++x)
      if (texelFetch(cloud_attenuation, ivec3(x, y, int(layer)), 0).r < 1.0) return true;
  return false;
}
#endif

// The smallest depth over texels [lo, hi] of the shadow map (inclusive,
// clamped to it), from the finest map that covers them in at most 4 x 4
// texels; -1 (shadow possible) when even the coarsest needs more.
float footprint_min(ivec2 lo, ivec2 hi) {
  ivec2 size = textureSize(shadow_map, 0);
  lo = clamp(lo, ivec2(0), size - 1);
  hi = clamp(hi, ivec2(0), size - 1);
  float m = 1.0;
  ivec2 e = hi - lo;
  if (e.x < 4 && e.y < 4) {
    for (int y = lo.y; y <= hi.y; ++y)
      for (int x = lo.x; x <= hi.x; ++x) m = min(m, texelFetch(shadow_map, ivec2(x, y), 0).r);
    return m;
  }
  ivec2 lo1 = lo / SHAFTS_CULL_MIN_BLOCK, hi1 = hi / SHAFTS_CULL_MIN_BLOCK;
  if (hi1.x - lo1.x < 4 && hi1.y - lo1.y < 4) {
    for (int y = lo1.y; y <= hi1.y; ++y)
      for (int x = lo1.x; x <= hi1.x; ++x) m = min(m, texelFetch(min_map1, ivec2(x, y), 0).r);
    return m;
  }
  ivec2 lo2 = lo1 / SHAFTS_CULL_MIN_BLOCK, hi2 = hi1 / SHAFTS_CULL_MIN_BLOCK;
  if (hi2.x - lo2.x < 4 && hi2.y - lo2.y < 4) {
    for (int y = lo2.y; y <= hi2.y; ++y)
      for (int x = lo2.x; x <= hi2.x; ++x) m = min(m, texelFetch(min_map2, ivec2(x, y), 0).r);
    return m;
  }
  return -1.0;
}

void main() {
  ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(tile, imageSize(ranges)))) return;
  ivec2 size = textureSize(ray_end, 0);
  ivec2 p0 = tile * SHAFTS_CULL_TILE;
  ivec2 p1 = min(p0 + SHAFTS_CULL_TILE, size);
  float T = 0.0;  // the tile's farthest ray end
  for (int y = p0.y; y < p1.y; ++y)
    for (int x = p0.x; x < p1.x; ++x) T = max(T, texelFetch(ray_end, ivec2(x, y), 0).r);

  uint first = pc.slice_count, last = 0u;
  // The corner rays through the tile's pixel edges (the fragments' rays
  // through pixel centres lie between them).
  vec3 r[4];
  float c[4];
  bool grazing = false;
  vec3 centre = vec3(0.0);
  for (int i = 0; i < 4; ++i) {
    vec2 px = vec2(i % 2 == 0 ? p0.x : p1.x, i / 2 == 0 ? p0.y : p1.y);
    r[i] = perspective_direction(frame, px / frame.output_size * 2.0 - 1.0);
    c[i] = dot(frame.shaft_normal, r[i]);
    grazing = grazing || !(c[i] > 1e-4);
    centre += r[i];
  }
  centre = normalize(centre);
  float cos_spread = 1.0;
  for (int i = 0; i < 4; ++i) cos_spread = min(cos_spread, dot(r[i], centre));
  // How far a ray inside the tile may lie outside the corners' hull at
  // distance t: the bulge t (1 - cos) of the sphere over the chord, doubled.
  float bulge = 2.0 * (1.0 - cos_spread);

  const bool terrain = frame.shaft_occluder == SHAFTS_OCCLUDER_TERRAIN;
  const float S = float(textureSize(shadow_map, 0).x);
  // Light-space units per metre (the map's x and y span 2 in clip space).
  mat4 L = frame.light_view_proj;
  float per_m_xy = max(length(vec3(L[0].x, L[1].x, L[2].x)), length(vec3(L[0].y, L[1].y, L[2].y)));
  float per_m_z = length(vec3(L[0].z, L[1].z, L[2].z));

  if (T > 0.0 && grazing) {
    // Rays (nearly) parallel to the slices: every slab in front of the ray
    // ends stays (the fragments decide).
    first = 0u;
    last = pc.slice_count - 1u;
  } else if (T > 0.0 && (terrain || bool(SHAFTS_CULL_CLOUDS))) {
    for (uint k = 0u; k < pc.slice_count; ++k) {
      float Da = pc.bound_min + float(k) * pc.slab, Db = Da + pc.slab;
      float ta_min = 1e30, tb_max = 0.0;
      for (int i = 0; i < 4; ++i) {
        ta_min = min(ta_min, max(Da / c[i], 0.0));
        tb_max = max(tb_max, Db / c[i]);
      }
      // This slab and all beyond lie behind every ray end. Not "the corners'
      // crossings are beyond T": a ray inside the tile meets a plane sooner
      // than every corner ray may (its cosine to the normal can exceed theirs
      // by the factor 1 / cos_spread: at a 1 x 1 output, where the tile is
      // the whole frustum, by 17%).
      if (ta_min * cos_spread >= T) break;
      // The region's corner points (camera-relative).
      vec3 q[12];
      int n = 0;
      for (int i = 0; i < 4; ++i) {
        q[n++] = r[i] * min(max(Da / c[i], 0.0), T);
        q[n++] = r[i] * min(Db / c[i], T);
        if (tb_max > T) q[n++] = r[i] * T;  // T cuts the slab somewhere in the tile
      }
      float margin = min(tb_max, T) * bulge;  // metres
      bool shadow = false;
      if (terrain) {
        vec3 lo = vec3(1e30), hi = vec3(-1e30);
        for (int i = 0; i < n; ++i) {
          vec3 a = (L * vec4(q[i], 1.0)).xyz;
          lo = min(lo, a);
          hi = max(hi, a);
        }
        vec3 widen = vec3(vec2(margin * per_m_xy), margin * per_m_z);
        lo -= widen;
        hi += widen;
        float z = min(hi.z, 1.0);  // the fragment compares min(p.z, 1)
        // Texels the 2 x 2 filter may read, one more on each side for rounding.
        ivec2 tlo = ivec2(floor((lo.xy * 0.5 + 0.5) * S - 0.5)) - 1;
        ivec2 thi = ivec2(floor((hi.xy * 0.5 + 0.5) * S - 0.5)) + 2;
        // Beyond the map the sampler's border reads lit.
        bool outside = any(greaterThan(tlo, ivec2(S - 1.0))) || any(lessThan(thi, ivec2(0)));
        shadow = !outside && footprint_min(tlo, thi) < z;
      }
#if SHAFTS_CULL_CLOUDS
      shadow = shadow || clouds_may_shadow(q, n, margin);
#endif
      if (shadow) {
        first = min(first, k);
        last = k;
      }
    }
  }
  imageStore(ranges, tile, uvec4(first, last, 0u, 0u));
}
