// Eq. 1 (paper §4) along one view ray, shared by the sky dome (sky_integrate)
// and the aerial perspective in front of the terrain (terrain.frag):
//   rayleigh = \int_0^L g_sun k_r rho_r g_view dt,   mie = \int_0^L g_sun k_m rho_m g_view dt,
// without the phase functions (constant along the ray for a distant sun) and
// without shadows (the paper renders the unshadowed scattering first and
// subtracts the shielded part in step 5). g_view (eq. 3) is accumulated in the
// same loop ("calculated iteratively in the same pass", §4.1); g_sun (eq. 2)
// comes from the precomputed table.
//
// Errata applied: extinction uses the Mie extinction coefficient (the paper
// uses the scattering coefficient k in eq. 2-3), and eq. 4's bracket is
// F_r k_r rho_r + F_m k_m rho_m.
//
// Samples are spaced quadratically from the camera, where density and g_view
// change fastest; each segment's g_view integral is exact for constant
// extinction, dt (1 - e^{-x}) / x with x = sigma dt (stable for tiny x).
#ifndef SHAFTS_SCATTERING_GLSL
#define SHAFTS_SCATTERING_GLSL

#include "gsun_table.glsl"

struct Inscatter {
  vec3 rayleigh;       // integral without F_r (and without I_s)
  vec3 mie;            // integral without F_m (and without I_s)
  vec3 transmittance;  // g_view from the camera to the end of the ray
};

// h0: camera altitude; mu: view zenith cosine; mu_sun: sun zenith cosine at
// the camera; nu: cosine between view and sun; L: length of the ray (m).
Inscatter integrate_inscatter(Atmosphere a, sampler2D gsun_table, float h0, float mu,
                              float mu_sun, float nu, float L, int steps) {
  float R = a.ground_radius;
  Inscatter r;
  r.rayleigh = vec3(0.0);
  r.mie = vec3(0.0);
  vec3 tau = vec3(0.0);
  float prev = 0.0;
  for (int i = 1; i <= steps; ++i) {
    float s = float(i) / float(steps);
    float t = L * s * s;
    float dt = t - prev;
    float tm = 0.5 * (prev + t);
    prev = t;
    float h = altitude_along_ray(R, h0, mu, tm);
    float mu_s = zenith_cosine_along_ray(R + h0, R + h, mu_sun, nu, tm);
    vec3 g_sun = gsun_lookup(gsun_table, a, h, mu_s);
    vec3 x = extinction_coefficient(a, h) * dt;
    vec3 seg = exp(-tau) * dt *
               vec3(one_minus_exp_neg_over_x(x.r), one_minus_exp_neg_over_x(x.g),
                    one_minus_exp_neg_over_x(x.b));
    r.rayleigh += g_sun * a.rayleigh_scattering * rayleigh_density(a, h) * seg;
    r.mie += g_sun * (a.mie_scattering * mie_density(a, h)) * seg;
    tau += x;
  }
  r.transmittance = exp(-tau);
  return r;
}

#endif
