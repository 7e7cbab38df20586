// The epipolar method's ray march (passes/epipolar.h; its sample march,
// epipolar_march_body.glsl): the single scattering the shadows remove
// in front of distance t_end along `dir`,
//   \int (1 - V G_p) g_sun k rho g_view dt   (Rayleigh and Mie apart, without
//                                            phase or I_s: those are applied
//                                            per pixel),
// with V from the terrain's shadow map and, with clouds, G_p from the clouds'
// attenuation buffer (paper §4.2) and the cloud density in the extinction, the
// same samples as the froxels' (shafts_shadowed_sample.glsl). Like the reference
// (shafts_raymarch.glsl) it covers only the part of the ray where a shadow is
// possible, the hull of the intervals inside the terrain's box and the cloud
// box swept away from the sun (swept_box.glsl), with g_view up to it by
// 16-point quadrature (shaft_view_optical_depth) and pc.steps equal midpoint
// steps across it, each weighted exactly for its constant extinction.
// The including shader declares `frame`, `pc`, `gsun_table`, `shadow_map`
// and, with SHAFTS_CLOUDS, `cloud_attenuation` and `cloud_density`.
#ifndef SHAFTS_EPIPOLAR_MARCH_GLSL
#define SHAFTS_EPIPOLAR_MARCH_GLSL

#include "swept_box.glsl"
#include "shafts_shadowed_sample.glsl"

void epipolar_missing(vec3 dir, float t_end, out vec3 rayleigh, out vec3 mie) {
  rayleigh = vec3(0.0);
  mie = vec3(0.0);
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
  for (uint i = 0u; i < pc.steps; ++i)
    shadowed_scatter_sample(dir, iv.x + (float(i) + 0.5) * dt, dt, tau, rayleigh, mie);
}

#endif
