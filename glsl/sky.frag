#version 450
// Paper §4.1 (Fig. 1 step 1): the sky dome drawn per pixel. The dome table
// holds eq. 1's Rayleigh and Mie integrals; here they are weighted by the
// phase functions for this pixel's phase angle and by the sun's intensity:
//   I_view = I_s (F_r(theta) rayleigh + F_m(theta) mie).
// F_r is eq. 5 corrected to 3/(16 pi)(1 + cos^2 theta) (the paper's
// (1 + cos theta) integrates to 0.75 over the sphere); F_m is eq. 6
// (Cornette-Shanks) with a denominator that stays accurate for g near 1.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "atmosphere.glsl"
#include "sky_dome.glsl"
#include "view.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D dome_rayleigh;
layout(set = 0, binding = 2) uniform sampler2D dome_mie;
layout(location = 0) in vec2 ndc;
layout(location = 0) out vec4 out_color;

void main() {
  vec3 view;
  if (!view_direction(frame, ndc, view)) {
    out_color = vec4(0.0);  // outside the fisheye circle
    return;
  }
  vec3 up = frame.up;
  vec3 sun = frame.sun_dir;
  float horizon = -horizon_dip(frame.atmo.ground_radius, max(frame.camera_altitude, 0.0));
  vec2 angles = dome_angles(view, sun, up);
  vec2 uv = dome_uv(angles.x, angles.y, horizon);
  vec3 ray = textureLod(dome_rayleigh, uv, 0.0).rgb * (1.0 / SHAFTS_DOME_SCALE);
  vec3 mie = textureLod(dome_mie, uv, 0.0).rgb * (1.0 / SHAFTS_DOME_SCALE);
  float c = dot(view, sun);
  vec3 radiance = frame.atmo.sun_irradiance *
                  (rayleigh_phase(c) * ray + cornette_shanks_phase(c, frame.atmo.mie_g) * mie);
  out_color = vec4(radiance * frame.pre_exposure, 1.0);  // pre-exposed (shared_types.h)
}
