#version 450
// The reference (passes/raymarch.h): per pixel, a ray march in
// fp32 of the in-scattering the shadows remove,
//   missing = I_s \int (1 - V(t) G_p(t)) g_sun (F_r k_r rho_r + F_m k_m rho_m)
//             g_view(t) T_cloud,view(t) dt,
// with the real altitude-varying densities, V from the shadow map, and G_p by
// its own march toward the sun through the cloud density texture (not the
// attenuation buffer). The offscreen buffer then holds hdr - missing, clamped
// at zero and counted like every method (shafts_stats.glsl).
//
// The march shares none of the slice methods' approximations: no slices, no
// constant density, no bound from the CPU. It covers the part of the ray where
// a shadow is possible at all, found here exactly: the hull of the ray's
// intervals inside the terrain's box swept away from the sun and the cloud
// box swept likewise (outside both, V = G_p = 1 exactly), up to where the ray
// ends (the terrain's depth; sky rays at the ground sphere or the top of the
// atmosphere). The optical depth from the camera to that interval is
// integrated first (steps / 4 midpoint steps), then `steps` equal steps
// cross the interval, each weighted exactly for its constant extinction,
// dt (1 - e^{-x}) / x. Variants (cmake/shader_variants.cmake): raymarch.comp
// and raymarch_clouds.comp (SHAFTS_CLOUDS 1).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
layout(set = 0, binding = 3) uniform sampler2D ray_end;  // shafts_ray_end.comp
layout(set = 0, binding = 4, rgba16f) uniform image2D hdr;
layout(set = 0, binding = 5, r32f) uniform writeonly image2D shaft_stats;
#if SHAFTS_CLOUDS
layout(set = 0, binding = 6) uniform sampler3D cloud_density;
#include "cloud_attenuation.glsl"
#endif
#include "shafts_common.glsl"
#include "shafts_stats.glsl"

layout(push_constant, std430) uniform RaymarchPushBlock { RaymarchPush pc; };  // shared_types.h

#include "swept_box.glsl"

#if SHAFTS_CLOUDS
float cloud_extinction(vec3 rel) {
  vec3 u = cloud_unit(frame, rel);
  if (!cloud_inside(u)) return 0.0;
  return textureLod(cloud_density, cloud_texture_coord(frame, u), 0.0).r;
}

// G_p by a march toward the sun through the box: exp(-optical depth).
float cloud_sun_transmittance(vec3 rel) {
  vec3 o = cloud_unit(frame, rel);
  vec3 s = (frame.cloud_rel_to_unit * vec4(frame.sun_dir, 0.0)).xyz;  // unit cube per metre
  float s0 = 0.0, s1 = 1e30;
  for (int i = 0; i < 3; ++i) {
    if (abs(s[i]) < 1e-20) {
      if (o[i] < 0.0 || o[i] > 1.0) return 1.0;
      continue;
    }
    float a = (0.0 - o[i]) / s[i], b = (1.0 - o[i]) / s[i];
    s0 = max(s0, min(a, b));
    s1 = min(s1, max(a, b));
  }
  if (!(s1 > s0)) return 1.0;
  // pc.sun_steps midpoint samples, eight per loop iteration (lavapipe ends
  // the loops of an invocation after 65535 iterations in all: passes/raymarch.h).
  uint groups = (pc.sun_steps + 7u) / 8u;
  float ds = (s1 - s0) / float(groups * 8u);
  vec3 step_u = s * ds;
  vec3 u = o + s * s0 + 0.5 * step_u;
  float sum = 0.0;
  for (uint i = 0u; i < groups; ++i) {
    for (int k = 0; k < 8; ++k) {  // constant trip count: unrolled by the compiler
      sum += textureLod(cloud_density, cloud_texture_coord(frame, u), 0.0).r;
      u += step_u;
    }
  }
  return exp(-sum * ds);
}
#endif

vec3 missing_inscatter(vec3 dir, float t_end, ivec2 p) {
  Atmosphere a = frame.atmo;
  vec3 sun = frame.sun_dir;
  float t_max = min(t_end, 1e7);
  vec2 iv = vec2(1e30, -1e30);
  vec2 part;
  if (frame.shaft_occluder == SHAFTS_OCCLUDER_TERRAIN &&
      swept_box_interval(frame.shaft_occluder_min, frame.shaft_occluder_max, sun,
                         vec3(0.0), dir, t_max, part))
    iv = vec2(min(iv.x, part.x), max(iv.y, part.y));
#if SHAFTS_CLOUDS
  vec2 cloud_iv = vec2(1e30, -1e30);
  vec3 o_u = cloud_unit(frame, vec3(0.0));
  vec3 d_u = (frame.cloud_rel_to_unit * vec4(dir, 0.0)).xyz;
  vec3 s_u = (frame.cloud_rel_to_unit * vec4(sun, 0.0)).xyz;
  if (swept_box_interval(vec3(0.0), vec3(1.0), s_u, o_u, d_u, t_max, part)) {
    iv = vec2(min(iv.x, part.x), max(iv.y, part.y));
    cloud_iv = part;
  }
#endif
  if (!(iv.y > iv.x)) return vec3(0.0);

  float R = a.ground_radius, h0 = max(frame.camera_altitude, 0.0), mu = dot(dir, frame.up);
  // Optical depth from the camera to the interval.
  vec3 tau = vec3(0.0);
  uint pre_steps = max(pc.steps / 4u, 1u);
  float dt0 = iv.x / float(pre_steps);
  for (uint i = 0u; i < pre_steps; ++i)
    tau += extinction_coefficient(a, altitude_along_ray(R, h0, mu, (float(i) + 0.5) * dt0)) * dt0;

  float nu = dot(dir, sun);
  float fr = rayleigh_phase(nu), fm = cornette_shanks_phase(nu, a.mie_g);
  float dt = (iv.y - iv.x) / float(pc.steps);
  vec3 missing = vec3(0.0);
  for (uint i = 0u; i < pc.steps; ++i) {
    float t = iv.x + (float(i) + 0.5) * dt;
    float h, mu_s;
    shaft_point(frame, dir, t, h, mu_s);
    vec3 rel = dir * t;
    vec3 beta = extinction_coefficient(a, h);
    float lit = shaft_visibility(shadow_map, frame, rel);
#if SHAFTS_CLOUDS
    float sigma_c = cloud_extinction(rel);
    beta += vec3(sigma_c);
    if (lit > 0.0 && t >= cloud_iv.x && t <= cloud_iv.y) lit *= cloud_sun_transmittance(rel);
#endif
    vec3 x = beta * dt;
    vec3 seg = exp(-tau) * dt *
               vec3(one_minus_exp_neg_over_x(x.r), one_minus_exp_neg_over_x(x.g),
                    one_minus_exp_neg_over_x(x.b));
    tau += x;
    if (lit >= 1.0) continue;
    vec3 g_sun = gsun_lookup(gsun_table, a, h, mu_s);
    vec3 sigma = fr * a.rayleigh_scattering * rayleigh_density(a, h) +
                 vec3(fm * a.mie_scattering * mie_density(a, h));
    missing += (1.0 - lit) * g_sun * sigma * seg;
  }
  return a.sun_irradiance * missing;
}

void main() {
  shaft_stats_begin();
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (all(lessThan(p, imageSize(hdr)))) {
    vec2 ndc = shaft_ndc(vec2(p) + 0.5, frame);
    vec3 dir;
    view_direction(frame, ndc, dir);
    float t_end = texelFetch(ray_end, p, 0).r;
    vec3 missing = missing_inscatter(dir, t_end, p);
    vec4 c = imageLoad(hdr, p);
    imageStore(hdr, p, vec4(shaft_clamp(c.rgb - missing * frame.pre_exposure), c.a));
  }
  shaft_stats_end();
}
