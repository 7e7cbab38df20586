#version 450
// Paper §4.1, eq. 2: the attenuation ratio g_sun of sunlight reaching a point,
// precomputed into a 2D table indexed by altitude and sun elevation (layout in
// gsun_table.glsl). Each texel integrates the optical depth from its altitude
// toward the sun to the top of the atmosphere; the visible fraction of the
// solar disk above the local horizon goes in alpha.
//
// Erratum: eq. 2 (and 3) use the scattering coefficient k as extinction. Mie
// particles absorb, so the Mie term here uses the Mie extinction coefficient.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "gsun_table.glsl"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D gsun_table;

// Steps on each side of the ray's lowest point. Sample spacing grows
// quadratically away from it, where the density is highest.
const int kSteps = 96;

vec3 optical_depth_segment(Atmosphere a, float h0, float mu, float t0, float t1) {
  // Integrates extinction over [t0, t1] with samples dense near t0.
  float R = a.ground_radius;
  vec3 tau = vec3(0.0);
  float prev = t0;
  for (int i = 1; i <= kSteps; ++i) {
    float s = float(i) / float(kSteps);
    float t = t0 + (t1 - t0) * s * s;
    float tm = 0.5 * (prev + t);
    float h = altitude_along_ray(R, h0, mu, tm);
    tau += extinction_coefficient(a, h) * abs(t - prev);
    prev = t;
  }
  return tau;
}

void main() {
  ivec2 texel = ivec2(gl_GlobalInvocationID.xy);
  if (texel.x >= SHAFTS_GSUN_WIDTH || texel.y >= SHAFTS_GSUN_HEIGHT) return;
  Atmosphere a = frame.atmo;
  vec2 hd = gsun_texel_params(a, texel);
  float h = hd.x, delta = hd.y;
  float R = a.ground_radius, R_top = a.top_radius;
  float dip = horizon_dip(R, h);
  // Below the horizon only the part of the disk that still shows is lit, and
  // that part is seen along the horizon ray: evaluate there.
  float elevation = max(delta, 0.0) - dip;
  float mu = sin(elevation);
  float L = distance_to_top_sphere(R, R_top, h, mu);
  // The lowest point of the ray is at t = -r mu when it heads downward.
  float t_low = clamp(-(R + h) * mu, 0.0, L);
  vec3 tau = optical_depth_segment(a, h, mu, t_low, L);
  if (t_low > 0.0) tau += optical_depth_segment(a, h, mu, t_low, 0.0);
  float visible = visible_disk_fraction(delta, a.sun_angular_radius);
  imageStore(gsun_table, texel, vec4(tau, visible));
}
