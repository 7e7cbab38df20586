// The numerically stable building blocks of engine/core/numerics.h in float, for
// the GPU passes, under the same names and with the same meaning (see that
// file for why each form is needed), plus the densities and coefficients of
// engine/core/atmosphere.h read from the Atmosphere struct (glsl/shared_types.h).
// Paper §4, eq. 1-6. Metres, radians; h is altitude above the ground sphere,
// kept apart from the radius R + h (in float R + h has a 0.5 m ulp).
//
// Includes shared_types.h (include-guarded, so it may come first too), from a
// shader with #extension GL_GOOGLE_include_directive : require.
#ifndef SHAFTS_ATMOSPHERE_GLSL
#define SHAFTS_ATMOSPHERE_GLSL

#include "shared_types.h"  // include-guarded: nothing if it already was

const float SHAFTS_PI = 3.14159265358979;

// (1 - e^{-x}) / x, stable near 0 (the direct form is 19% off at x = 1e-7).
// GLSL has no expm1: below |x| = 0.5 the Taylor series sum (-x)^n / (n+1)!
// to n = 9 (truncation < 3e-11); above, the direct form loses at most
// ulp(1) e^{-x} / (1 - e^{-x}) < 2e-7 relative.
float one_minus_exp_neg_over_x(float x) {
  if (abs(x) < 0.5) {
    // Horner: 1 - x/2 (1 - x/3 (1 - x/4 (... (1 - x/10))))
    float s = 1.0 - x / 10.0;
    s = 1.0 - x / 9.0 * s;
    s = 1.0 - x / 8.0 * s;
    s = 1.0 - x / 7.0 * s;
    s = 1.0 - x / 6.0 * s;
    s = 1.0 - x / 5.0 * s;
    s = 1.0 - x / 4.0 * s;
    s = 1.0 - x / 3.0 * s;
    return 1.0 - x / 2.0 * s;
  }
  return (1.0 - exp(-x)) / x;
}

// 1 + g^2 - 2 g cos(theta) as (1 - g)^2 + 2 g (1 - cos(theta)).
float phase_denominator(float g, float cos_theta) {
  float one_minus_g = 1.0 - g;
  return one_minus_g * one_minus_g + 2.0 * g * (1.0 - cos_theta);
}

// Rayleigh phase 3/(16 pi) (1 + cos^2); the paper's eq. 5 prints
// (1 + cos), an erratum (it integrates to 0.75 over the sphere).
float rayleigh_phase(float cos_theta) {
  return 3.0 / (16.0 * SHAFTS_PI) * (1.0 + cos_theta * cos_theta);
}

// Cornette-Shanks phase (eq. 6) with the stable denominator.
float cornette_shanks_phase(float cos_theta, float g) {
  float one_minus_g2 = (1.0 - g) * (1.0 + g);
  float d = phase_denominator(g, cos_theta);
  return 3.0 * one_minus_g2 / (8.0 * SHAFTS_PI * (2.0 + g * g)) * (1.0 + cos_theta * cos_theta) /
         (d * sqrt(d));
}

// (R + h_a)^2 - (R + h_b)^2 without forming the squared radii.
float radius_squared_difference(float R, float h_a, float h_b) {
  return (h_a - h_b) * (2.0 * R + h_a + h_b);
}

// Zenith cosine of the geometric horizon from altitude h.
float horizon_cosine(float R, float h) {
  h = max(h, 0.0);
  return -sqrt(h * (2.0 * R + h)) / (R + h);
}

// Angle of the horizon below the local horizontal (radians, >= 0).
float horizon_dip(float R, float h) {
  h = max(h, 0.0);
  return atan(sqrt(h * (2.0 * R + h)), R);
}

bool ray_hits_ground(float R, float h, float mu) {
  h = max(h, 0.0);
  float rmu = (R + h) * mu;
  return mu < 0.0 && rmu * rmu > h * (2.0 * R + h);
}

// Distance to the ground sphere along mu, or -1 if the ray misses it.
float distance_to_ground(float R, float h, float mu) {
  h = max(h, 0.0);
  float b = (R + h) * mu;
  float c = h * (2.0 * R + h);
  float disc = b * b - c;
  if (mu >= 0.0 || disc < 0.0) return -1.0;
  float q = -b + sqrt(disc);
  return q > 0.0 ? c / q : 0.0;
}

// Distance along mu to where the ray leaves the sphere of radius R_top.
float distance_to_top_sphere(float R, float R_top, float h, float mu) {
  float h_top = R_top - R;
  float b = (R + h) * mu;
  float c = radius_squared_difference(R, h, h_top);
  float disc = b * b - c;
  if (disc < 0.0) return 0.0;
  float root = sqrt(disc);
  if (b < 0.0) return -b + root;
  float q = -(b + root);
  return q < 0.0 ? max(c / q, 0.0) : 0.0;
}

// Altitude at distance t along the ray from altitude h with zenith cosine mu.
float altitude_along_ray(float R, float h, float mu, float t) {
  float r = R + h;
  float num = h * (2.0 * R + h) + t * (t + 2.0 * r * mu);
  float r_t = sqrt(max(r * r + t * (t + 2.0 * r * mu), 0.0));
  return num / (r_t + R);
}

// Zenith cosine at distance t along a ray from radius r_start of a direction
// with zenith cosine mu_d at the start and cosine nu to the ray.
float zenith_cosine_along_ray(float r_start, float r_at_t, float mu_d, float nu, float t) {
  return clamp((r_start * mu_d + t * nu) / r_at_t, -1.0, 1.0);
}

// Fraction of the sun disk (angular radius `radius`) above a straight
// horizon, its centre `elevation_above_horizon` above it.
float visible_disk_fraction(float elevation_above_horizon, float radius) {
  if (!(radius > 0.0)) return elevation_above_horizon >= 0.0 ? 1.0 : 0.0;
  float d = clamp(elevation_above_horizon / radius, -1.0, 1.0);
  return clamp(0.5 + (d * sqrt(1.0 - d * d) + asin(d)) / SHAFTS_PI, 0.0, 1.0);
}

// --- The medium (eq. 2-4), parameters from the Atmosphere struct ----------

float rayleigh_density(Atmosphere atmo, float h) { return exp(-h / atmo.rayleigh_scale_height); }
float mie_density(Atmosphere atmo, float h) { return exp(-h / atmo.mie_scale_height); }

vec3 rayleigh_scattering_coefficient(Atmosphere atmo, float h) {
  return atmo.rayleigh_scattering * rayleigh_density(atmo, h);
}
float mie_scattering_coefficient(Atmosphere atmo, float h) {
  return atmo.mie_scattering * mie_density(atmo, h);
}

// Rayleigh scattering (no absorption) plus Mie EXTINCTION: the paper's eq.
// 2-3 attenuate by the scattering coefficients, an erratum (aerosols absorb).
vec3 extinction_coefficient(Atmosphere atmo, float h) {
  return atmo.rayleigh_scattering * rayleigh_density(atmo, h) +
         atmo.mie_extinction * mie_density(atmo, h);
}

#endif  // SHAFTS_ATMOSPHERE_GLSL
