#version 450
// Paper §4.1 (Fig. 1 step 1): the sky dome drawn per pixel. The dome table
// holds eq. 1's Rayleigh and Mie integrals; here they are weighted by the
// phase functions for this pixel's phase angle and by the sun's intensity:
//   I_view = I_s (F_r(theta) rayleigh + F_m(theta) mie).
// F_r is eq. 5 corrected to 3/(16 pi)(1 + cos^2 theta) (the paper's
// (1 + cos theta) integrates to 0.75 over the sphere); F_m is eq. 6
// (Cornette-Shanks) with a denominator that stays accurate for g near 1.
//
// Plus the sun's disc (passes/sky.h says why here and not in the dome): a
// uniform disc of radiance I_s / Omega, attenuated by the transmittance along
// the pixel's ray, box-filtered over the pixel.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "shared_types.h"
#include "atmosphere.glsl"
#include "gsun_table.glsl"
#include "sky_dome.glsl"
#include "view.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D dome_rayleigh;
layout(set = 0, binding = 2) uniform sampler2D dome_mie;
layout(set = 0, binding = 3) uniform sampler2D gsun_table;
layout(location = 0) in vec2 ndc;
layout(location = 0) out vec4 out_color;

// 1 in a perspective frame's pipeline (passes/sky.cpp), where the view
// directions need no test of frame.projection: lavapipe runs both sides of
// a branch on a uniform, so each of a pixel's five directions paid for the
// fisheye's too. The same directions, bit for bit.
layout(constant_id = 0) const uint kPerspectiveOnly = 0u;
bool sky_view_direction(vec2 p, out vec3 dir) {
  if (kPerspectiveOnly != 0u) {
    dir = perspective_direction(frame, p);
    return true;
  }
  return view_direction(frame, p, dir);
}

// The fraction of the pixel around `view` that the sun's disc covers. In
// the plane tangent to the sky at the sun (gnomonic: the disc is a circle of
// radius tan r there) the pixel is the rectangle spanned by the steps to the
// neighbouring pixels' directions; the covered area is the integral across
// the rectangle of its height inside the circle, a 1D midpoint rule over the
// part of the rectangle the circle spans (32 steps: the integrand is smooth
// but for two kinks; a pixel wholly inside gets exactly 1). Only pixels
// within a pixel of the disc get here.
float sun_disc_coverage(vec3 view, vec3 step_x, vec3 step_y, vec3 sun, float radius) {
  vec3 e1 = step_x - dot(step_x, sun) * sun;
  float len1 = length(e1);
  if (!(len1 > 0.0)) return 0.0;
  e1 /= len1;
  vec3 e2 = cross(sun, e1);
  vec3 c3 = view / dot(view, sun);
  vec2 c = vec2(dot(c3, e1), dot(c3, e2));
  float hx = 0.5 * len1, hy = 0.5 * abs(dot(step_y, e2));
  if (!(hx > 0.0 && hy > 0.0)) return 0.0;
  float R = tan(radius);
  float t0 = max(c.x - hx, -R), t1 = min(c.x + hx, R);
  if (!(t1 > t0)) return 0.0;
  const int n = 32;
  float dt = (t1 - t0) / float(n), area = 0.0;
  // Not unrolled: unrolled, its 32 steps ran (masked) in every pixel, as
  // lavapipe does not branch around the disc's early returns; a loop ends
  // once no pixel of the block is in it.
  [[dont_unroll]] for (int i = 0; i < n; ++i) {
    float t = t0 + (float(i) + 0.5) * dt;
    float s = sqrt(max(R * R - t * t, 0.0));
    area += max(min(c.y + hy, s) - max(c.y - hy, -s), 0.0);
  }
  return clamp(area * dt / (4.0 * hx * hy), 0.0, 1.0);
}

// The disc's radiance in this pixel (not pre-exposed): I_s / Omega times the
// transmittance along the ray (the g_sun table's optical depth at the ray's
// elevation; the table's visible fraction of the disk is left out, the
// horizon cuts the pixel here) times the coverage. Nothing below the
// horizon (the ground is there) or without a disc.
vec3 sun_disc(vec3 view, float elevation, float horizon) {
  Atmosphere a = frame.atmo;
  float r = a.sun_angular_radius;
  if (frame.sun_disc != SHAFTS_SUN_DISC_ON || !(r > 0.0) || elevation < horizon) return vec3(0.0);
  vec3 sun = frame.sun_dir;
  // The steps to the neighbouring pixels' directions (one-sided where a
  // neighbour is outside the fisheye's circle).
  vec2 px = 2.0 / frame.output_size;
  vec3 xp, xm, yp, ym;
  bool has_xp = sky_view_direction(ndc + vec2(px.x, 0.0), xp);
  bool has_xm = sky_view_direction(ndc - vec2(px.x, 0.0), xm);
  bool has_yp = sky_view_direction(ndc + vec2(0.0, px.y), yp);
  bool has_ym = sky_view_direction(ndc - vec2(0.0, px.y), ym);
  vec3 step_x = has_xp && has_xm ? 0.5 * (xp - xm) : (has_xp ? xp - view : view - xm);
  vec3 step_y = has_yp && has_ym ? 0.5 * (yp - ym) : (has_yp ? yp - view : view - ym);
  float reach = r + length(step_x) + length(step_y);
  if (dot(view, sun) < cos(reach)) return vec3(0.0);
  float coverage = sun_disc_coverage(view, step_x, step_y, sun, r);
  if (!(coverage > 0.0)) return vec3(0.0);
  float h = max(frame.camera_altitude, 0.0);
  float delta = elevation + horizon_dip(a.ground_radius, h);
  vec3 transmittance = exp(-textureLod(gsun_table, gsun_uv(a, h, delta), 0.0).rgb);
  // 2 pi (1 - cos r) without cancellation (passes/sky.cpp, sun_disc_solid_angle).
  float s = sin(0.5 * r);
  float omega = 4.0 * SHAFTS_PI * s * s;
  return a.sun_irradiance / omega * transmittance * coverage;
}

void main() {
  vec3 view;
  if (!sky_view_direction(ndc, view)) {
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
  // The disc is clamped where it is brighter than the pre-exposure stores:
  // only where the tonemap is already white (engine/frame/frame.cpp).
  vec3 disc = min(sun_disc(view, angles.x, horizon) * frame.pre_exposure,
                  vec3(SHAFTS_SUN_DISC_STORED_MAX));
  out_color = vec4(radiance * frame.pre_exposure + disc, 1.0);  // pre-exposed (shared_types.h)
}
