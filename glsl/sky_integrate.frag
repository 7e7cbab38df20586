#version 450
// Paper §4.1, eq. 1-6 (Fig. 1 step 1): the intensity of the sky, integrated
// per texel of the sky dome table in the fragment shader, "iteratively in the
// same pass" together with g_view (eq. 3). g_sun (eq. 2) comes from the
// precomputed table. The phase functions are applied later per pixel (see
// sky_dome.glsl for why that is exact), so this writes the Rayleigh and Mie
// integrals separately:
//   rayleigh = \int g_sun k_r rho_r g_view dt,  mie = \int g_sun k_m rho_m g_view dt.
// The integral itself, and the errata it applies: scattering.glsl. (Also: it
// is k_r that goes as lambda^-4, per channel, not the phase function.)
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "scattering.glsl"
#include "sky_dome.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(location = 0) out vec4 out_rayleigh;
layout(location = 1) out vec4 out_mie;

// Samples along the view ray, spaced quadratically from the camera (density
// and g_view both change fastest near it). 64 steps stay 4x inside the
// tests' bounds against the converged CPU integral (tests/sky_test.cpp: 1e-2,
// 3e-2 at 1 degree; past 128 steps what is left is the table's interpolation
// and fp16) and make a frame that recomputes the dome 8x cheaper than 256.
const int kSteps = 64;

void main() {
  Atmosphere a = frame.atmo;
  float R = a.ground_radius, R_top = a.top_radius;
  float h0 = max(frame.camera_altitude, 0.0);
  float horizon = -horizon_dip(R, h0);
  vec3 ea = dome_texel_direction(ivec2(gl_FragCoord.xy), horizon);
  float elevation = ea.x, azimuth = ea.y;
  bool to_ground = ea.z > 0.5;
  // Local frame: up = +Y, the sun in the XY plane.
  float sun_elevation = frame.sun_altitude;
  float mu = sin(elevation);
  float mu_sun = sin(sun_elevation);
  float nu = cos(elevation) * cos(sun_elevation) * cos(azimuth) + mu * mu_sun;  // cos(view, sun)
  float L;
  if (to_ground) {
    // Lower half: the ray ends on the ground (at the exact horizon, at the
    // tangent point: the discriminant is clamped, not tested).
    float r = R + h0;
    float b = r * mu, c = h0 * (2.0 * R + h0);
    float q = -b + sqrt(max(b * b - c, 0.0));
    L = q > 0.0 ? c / q : 0.0;
  } else {
    L = distance_to_top_sphere(R, R_top, h0, mu);
  }
  Inscatter r = integrate_inscatter(a, gsun_table, h0, mu, mu_sun, nu, L, kSteps);
  out_rayleigh = vec4(r.rayleigh * SHAFTS_DOME_SCALE, 1.0);
  out_mie = vec4(r.mie * SHAFTS_DOME_SCALE, 1.0);
}
