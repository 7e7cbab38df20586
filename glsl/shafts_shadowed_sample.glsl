// One midpoint sample of the single scattering the shadows remove, shared by
// the froxels' cells (froxel_scatter.comp) and epipolar sampling's marches
// (epipolar_march.glsl): at distance t along `dir`, over a step dt,
//   (1 - V G_p) g_sun k rho   (Rayleigh and Mie apart, without phase)
// weighted dt (1 - e^{-x}) / x e^{-tau} for the step's constant extinction
// x / dt (air and, with SHAFTS_CLOUDS, the cloud density), tau the optical
// depth in front of it, which the sample then adds x to. V is the terrain's
// shadow map, G_p the clouds' attenuation buffer (paper §4.2), as the slices
// and the ray march take them (shafts_common.glsl, cloud_attenuation.glsl).
// Not the reference's (raymarch.comp), which stays independent.
// The including shader declares `frame`, `gsun_table`, `shadow_map` and, with
// SHAFTS_CLOUDS, `cloud_attenuation` and `cloud_density`, and includes
// shafts_common.glsl first.
#ifndef SHAFTS_SHADOWED_SAMPLE_GLSL
#define SHAFTS_SHADOWED_SAMPLE_GLSL

// The step once its lit fraction V G_p is known, at altitude h and sun
// zenith cosine mu_s with extinction beta.
void shadowed_scatter_add(Atmosphere a, float h, float mu_s, vec3 beta, vec3 lit, float dt,
                          inout vec3 tau, inout vec3 rayleigh, inout vec3 mie) {
  vec3 x = beta * dt;
  vec3 seg = exp(-tau) * dt *
             vec3(one_minus_exp_neg_over_x(x.r), one_minus_exp_neg_over_x(x.g),
                  one_minus_exp_neg_over_x(x.b));
  tau += x;
  vec3 shadow = 1.0 - lit;
  if (!any(greaterThan(shadow, vec3(0.0)))) return;
  vec3 g_sun = gsun_lookup(gsun_table, a, h, mu_s);
  rayleigh += shadow * g_sun * a.rayleigh_scattering * rayleigh_density(a, h) * seg;
  mie += shadow * g_sun * (a.mie_scattering * mie_density(a, h)) * seg;
}

void shadowed_scatter_sample(vec3 dir, float t, float dt, inout vec3 tau, inout vec3 rayleigh,
                             inout vec3 mie) {
  Atmosphere a = frame.atmo;
  float h, mu_s;
  shaft_point(frame, dir, t, h, mu_s);
  vec3 rel = dir * t;
  vec3 beta = extinction_coefficient(a, h);
  vec3 lit = vec3(shaft_visibility(shadow_map, frame, rel));  // V
#if SHAFTS_CLOUDS
  vec3 u = cloud_unit(frame, rel);
  if (cloud_inside(u)) beta += vec3(textureLod(cloud_density, cloud_texture_coord(frame, u), 0.0).r);
  lit *= cloud_transmittance_to_sun(cloud_attenuation, frame, rel);  // G_p
#endif
  shadowed_scatter_add(a, h, mu_s, beta, lit, dt, tau, rayleigh, mie);
}

// The same sample with V known to be `v`, 1 or 0 (the epipolar method's
// min/max trees, glsl/epipolar_tree.glsl): no shadow-map test; lit without
// clouds, only the extinction (nothing is missing there); shadowed, no G_p.
void shadowed_scatter_sample_known(vec3 dir, float t, float dt, float v, inout vec3 tau,
                                   inout vec3 rayleigh, inout vec3 mie) {
  Atmosphere a = frame.atmo;
  float h, mu_s;
  shaft_point(frame, dir, t, h, mu_s);
  vec3 rel = dir * t;
  vec3 beta = extinction_coefficient(a, h);
  vec3 lit = vec3(0.0);
#if SHAFTS_CLOUDS
  vec3 u = cloud_unit(frame, rel);
  if (cloud_inside(u)) beta += vec3(textureLod(cloud_density, cloud_texture_coord(frame, u), 0.0).r);
  if (v > 0.0) lit = cloud_transmittance_to_sun(cloud_attenuation, frame, rel);  // G_p
#else
  if (v > 0.0) {
    tau += beta * dt;
    return;
  }
#endif
  shadowed_scatter_add(a, h, mu_s, beta, lit, dt, tau, rayleigh, mie);
}

#endif
