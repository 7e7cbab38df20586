// The epipolar method's ray march (passes/epipolar.h; its sample march,
// epipolar_march.comp): the single scattering the shadows remove
// in front of distance t_end along `dir`,
//   \int (1 - V G_p) g_sun k rho g_view dt   (Rayleigh and Mie apart, without
//                                            phase or I_s: those are applied
//                                            per pixel),
// with V from the terrain's shadow map and, with clouds, G_p from the clouds'
// attenuation buffer (paper §4.2) and the cloud density in the extinction, the
// same samples as the froxels' (shafts_shadowed_sample.glsl). Like the reference
// (raymarch.comp) it covers only the part of the ray where a shadow is
// possible, the hull of the intervals inside the terrain's box and the cloud
// box swept away from the sun (swept_box.glsl), with g_view up to it by
// 16-point quadrature (shaft_view_optical_depth) and pc.steps equal midpoint
// steps across it, each weighted exactly for its constant extinction.
// The including shader declares `frame`, `pc`, `gsun_table`, `shadow_map`
// and, with SHAFTS_CLOUDS, `cloud_attenuation` and `cloud_density`, with
// SHAFTS_EPIPOLAR_TREES `epipolar_tree`.
#ifndef SHAFTS_EPIPOLAR_MARCH_GLSL
#define SHAFTS_EPIPOLAR_MARCH_GLSL

#include "swept_box.glsl"
#include "shafts_shadowed_sample.glsl"
#if SHAFTS_EPIPOLAR_TREES
#include "epipolar.glsl"
#include "epipolar_tree.glsl"

// A view ray of line l in its tree's row (epipolar_tree.glsl): texels along
// the row per metre (rs) and the light-space depth at the camera and per
// metre. False where the tree cannot classify it (the ray runs along the sun
// or strays off the row by more than the entries' margin by t_last).
bool epipolar_tree_ray(uint l, vec3 dir, float t_last, out float rs, out float z0,
                       out float zs) {
  rs = z0 = zs = 0.0;
  vec2 size = vec2(textureSize(shadow_map, 0));
  vec2 o, a;
  if (!epipolar_row(l, size, o, a)) return false;
  vec4 c0 = frame.light_view_proj * vec4(0.0, 0.0, 0.0, 1.0);
  vec4 cd = frame.light_view_proj * vec4(dir, 0.0);
  vec2 d = cd.xy / c0.w * 0.5 * size;
  rs = dot(d, a);
  z0 = c0.z / c0.w;
  zs = cd.z / c0.w;
  return rs > 1e-6 && abs(d.x * a.y - d.y * a.x) * t_last <= kEpipolarTreeStray;
}

// Node n of level j of line l's tree against the ray's steps with t in
// [ta, tb]: 1 every one of them lit, -1 every one shadowed, 0 either may be.
int epipolar_classify(uint l, uint j, uint n, float ta, float tb, float rs, float z0, float zs) {
  float t0 = max(ta, float(n << j) * pc.tree_spacing / rs);
  float t1 = min(tb, float((n + 1u) << j) * pc.tree_spacing / rs);
  float za = min(z0 + t0 * zs, 1.0), zb = min(z0 + t1 * zs, 1.0);  // the filter's clamped depth
  vec2 m = texelFetch(epipolar_tree, ivec2(l, epipolar_tree_y(j, n)), 0).rg;
  if (max(za, zb) <= m.x) return 1;
  if (min(za, zb) > m.y) return -1;
  return 0;
}
#endif

// `decided`: the steps the trees took the shadow test from (0 without them).
void epipolar_missing(uint l, vec3 dir, float t_end, out vec3 rayleigh, out vec3 mie,
                      out uint decided) {
  rayleigh = vec3(0.0);
  mie = vec3(0.0);
  decided = 0u;
  vec3 sun = frame.sun_dir;
  float t_max = min(t_end, pc.far);
  if (!(t_max > 0.0)) return;
  vec2 iv = vec2(1e30, -1e30);
  vec2 part;
  if (frame.shaft_occluder == SHAFTS_OCCLUDER_TERRAIN &&
      swept_box_interval(frame.shaft_occluder_min, frame.shaft_occluder_max, sun, vec3(0.0), dir,
                         t_max, part))
    iv = vec2(min(iv.x, part.x), max(iv.y, part.y));
#if SHAFTS_CLOUDS
  vec3 o_u = cloud_unit(frame, vec3(0.0));
  vec3 d_u = (frame.cloud_rel_to_unit * vec4(dir, 0.0)).xyz;
  vec3 s_u = (frame.cloud_rel_to_unit * vec4(sun, 0.0)).xyz;
  if (swept_box_interval(vec3(0.0), vec3(1.0), s_u, o_u, d_u, t_max, part))
    iv = vec2(min(iv.x, part.x), max(iv.y, part.y));
#endif
  if (!(iv.y > iv.x)) return;
  vec3 tau = shaft_view_optical_depth(frame, dir, iv.x);
  float dt = (iv.y - iv.x) / float(pc.steps);
  float t_last = iv.x + (float(pc.steps) - 0.5) * dt;
#if SHAFTS_EPIPOLAR_TREES
  float rs, z0, zs;
  if (frame.shaft_occluder != SHAFTS_OCCLUDER_TERRAIN ||
      !epipolar_tree_ray(l, dir, t_last, rs, z0, zs))
#endif
  {
    for (uint i = 0u; i < pc.steps; ++i)
      shadowed_scatter_sample(dir, iv.x + (float(i) + 0.5) * dt, dt, tau, rayleigh, mie);
    return;
  }
#if SHAFTS_EPIPOLAR_TREES
  // The same midpoint steps, the shadow map tested only where the tree
  // cannot tell: from each step, the largest node holding it whose part of
  // the ray is all lit or all shadowed takes every step in it.
  uint top = uint(findMSB(pc.tree_entries));
  uint i = 0u;
  while (i < pc.steps) {
    float t = iv.x + (float(i) + 0.5) * dt;
    float k = floor(t * rs / pc.tree_spacing);
    int c = 0;
    if (k < float(pc.tree_entries)) c = epipolar_classify(l, 0u, uint(k), t, t_last, rs, z0, zs);
    if (c == 0) {  // past the row's end, or the filter may read both
      shadowed_scatter_sample(dir, t, dt, tau, rayleigh, mie);
      ++i;
      continue;
    }
    uint j = 0u, n = uint(k);
    while (j < top && epipolar_classify(l, j + 1u, n >> 1u, t, t_last, rs, z0, zs) == c) {
      ++j;
      n >>= 1u;
    }
    // Its steps: those before the node's far end.
    float t_node = float((n + 1u) << j) * pc.tree_spacing / rs;
    uint end = uint(clamp(ceil((t_node - iv.x) / dt - 0.5), float(i + 1u), float(pc.steps)));
    float v = c > 0 ? 1.0 : 0.0;
    decided += end - i;
    for (; i < end; ++i)
      shadowed_scatter_sample_known(dir, iv.x + (float(i) + 0.5) * dt, dt, v, tau, rayleigh, mie);
  }
#endif
}

#endif
