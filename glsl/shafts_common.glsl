// Shared by the shafts passes (paper §5, eq. 7; passes/shafts.h): the view
// ray of a pixel and where it ends, the terrain visibility V from the shadow
// map, and I_v, the unshadowed in-scattering per metre at a point of the ray.
// Include after shared_types.h; the including shader declares `frame`.
#ifndef SHAFTS_COMMON_GLSL
#define SHAFTS_COMMON_GLSL

#include "atmosphere.glsl"
#include "gsun_table.glsl"
#include "scatter_volume.glsl"
#include "view.glsl"

// The distance along a pixel's view ray to where it ends (the terrain, the
// ground sphere or the top of the atmosphere) is the r of its texel in the
// shafts_ray_end image (shafts_ray_end.comp); g is 1 on terrain.

// Normalised device coordinates of a pixel centre (y down, as Vulkan's).
vec2 shaft_ndc(vec2 frag_coord, FrameUniforms f) { return frag_coord / f.output_size * 2.0 - 1.0; }

// V of eq. 7 at a camera-relative point: the shadow map compared once with
// the sampler's 2x2 filter (Device::shadow_compare; outside the map the white
// border reads lit). Without terrain there is no shadow map to read: 1.
// The reference depth is clamped to the map's far plane, 1: a point of the
// medium may lie farther from the sun than every caster (the sky beyond the
// terrain, with the sun behind the camera), and there a texel no caster
// covers (cleared to 1) must read lit, while one a caster covers (< 1) still
// reads shadowed. D32_SFLOAT references are not clamped by the sampler; left
// unclamped, that air was taken for shadow (measured: the full-volume sky 40%
// too dark with the sun behind the camera).
float shaft_visibility(sampler2DShadow shadow_map, FrameUniforms f, vec3 rel) {
  if (f.shaft_occluder != SHAFTS_OCCLUDER_TERRAIN) return 1.0;
  vec4 c = f.light_view_proj * vec4(rel, 1.0);
  vec3 p = c.xyz / c.w;
  return texture(shadow_map, vec3(p.xy * 0.5 + 0.5, min(p.z, 1.0)));
}

// Altitude and sun zenith cosine at distance t along the view ray `dir`.
void shaft_point(FrameUniforms f, vec3 dir, float t, out float h, out float mu_s) {
  float R = f.atmo.ground_radius;
  float h0 = max(f.camera_altitude, 0.0);
  vec3 up = f.up, sun = f.sun_dir;
  h = altitude_along_ray(R, h0, dot(dir, up), t);
  mu_s = zenith_cosine_along_ray(R + h0, R + h, dot(sun, up), dot(dir, sun), t);
}

// Optical depth of the real (altitude-varying) medium from the camera to
// distance t along `dir`: 8-point Gauss-Legendre in two panels, [0, t/4] and
// [t/4, t] (the density falls fastest near the camera on rays that climb).
const float kGL8x[8] = float[](-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                               -0.1834346424956498, 0.1834346424956498, 0.5255324099163290,
                               0.7966664774136267, 0.9602898564975363);
const float kGL8w[8] = float[](0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                               0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                               0.2223810344533745, 0.1012285362903763);
vec3 shaft_view_optical_depth(FrameUniforms f, vec3 dir, float t) {
  Atmosphere a = f.atmo;
  float R = a.ground_radius, h0 = max(f.camera_altitude, 0.0), mu = dot(dir, f.up);
  vec3 tau = vec3(0.0);
  float edges[3] = float[](0.0, 0.25 * t, t);
  for (int panel = 0; panel < 2; ++panel) {
    float half_len = 0.5 * (edges[panel + 1] - edges[panel]);
    float mid = 0.5 * (edges[panel + 1] + edges[panel]);
    for (int i = 0; i < 8; ++i) {
      float h = altitude_along_ray(R, h0, mu, mid + half_len * kGL8x[i]);
      tau += kGL8w[i] * half_len * extinction_coefficient(a, h);
    }
  }
  return tau;
}

// I_v of eq. 7 (radiance per metre of ray, not pre-exposed): the unshadowed
// single scattering at distance t along `dir`,
//   I_s g_sun (F_r k_r rho_r + F_m k_m rho_m) g_view(t).
// g_sun is the table's (eq. 2, the real medium). The densities and g_view
// depend on `local` and `view_attenuation` (the slices pass their
// specialization constants, glsl/shafts_slice.frag; call it with
// compile-time values, see there):
//   local false (SHAFTS_DENSITY_CONSTANT): the paper's constant density,
//          rho_r = shaft_rho_r, rho_m = shaft_rho_m, and
//          g_view = exp(-(k_r rho_r + k_m,ext rho_m) t);
//   local true (SHAFTS_DENSITY_LOCAL): the real density at the point, g_view
//          integrated along the ray (shaft_view_optical_depth, 16 points);
//          the slices take the same from the scattering volume instead
//          (shaft_inscatter_from_volume);
//   view_attenuation false: no g_view at all (the measured alternative of
//          decision 1).
vec3 shaft_inscatter(sampler2D gsun_table, FrameUniforms f, vec3 dir, float t, bool local,
                     bool view_attenuation) {
  Atmosphere a = f.atmo;
  float h, mu_s;
  shaft_point(f, dir, t, h, mu_s);
  vec3 g_sun = gsun_lookup(gsun_table, a, h, mu_s);
  float nu = dot(dir, f.sun_dir);
  float rho_r, rho_m;
  vec3 tau;
  if (local) {
    rho_r = rayleigh_density(a, h);
    rho_m = mie_density(a, h);
    tau = shaft_view_optical_depth(f, dir, t);
  } else {
    rho_r = f.shaft_rho_r;
    rho_m = f.shaft_rho_m;
    tau = (a.rayleigh_scattering * rho_r + a.mie_extinction * rho_m) * t;
  }
  vec3 g_view = view_attenuation ? exp(-tau) : vec3(1.0);
  vec3 sigma = rayleigh_phase(nu) * a.rayleigh_scattering * rho_r +
               vec3(cornette_shanks_phase(nu, a.mie_g) * a.mie_scattering * rho_m);
  return a.sun_irradiance * g_sun * sigma * g_view;
}

// I_v at the real density with g_view, as shaft_inscatter(local true,
// view_attenuation true), with g_view from the camera's scattering volume
// (one filtered fetch of the mean extinction, glsl/scatter_volume.glsl)
// instead of a 16-point quadrature. The mean extinction, not g_view or
// g_sun g_view itself: it is constant in a homogeneous medium, where g_view
// falls e-fold within a depth slice at fog densities (measured on the wall
// scene of tests/shafts_test.cpp, full volume at n = 256: relative L1 0.024
// interpolating g_sun g_view, 0.005 with the 16-point quadrature).
vec3 shaft_inscatter_from_volume(sampler2D gsun_table, sampler3D extinction, FrameUniforms f,
                                 vec2 ndc, vec3 dir, float t) {
  Atmosphere a = f.atmo;
  float h, mu_s;
  shaft_point(f, dir, t, h, mu_s);
  vec3 g_sun = gsun_lookup(gsun_table, a, h, mu_s);
  float nu = dot(dir, f.sun_dir);
  vec3 sigma = rayleigh_phase(nu) * a.rayleigh_scattering * rayleigh_density(a, h) +
               vec3(cornette_shanks_phase(nu, a.mie_g) * a.mie_scattering * mie_density(a, h));
  return a.sun_irradiance * g_sun * sigma * aerial_transmittance(extinction, f, ndc, t);
}

#endif
