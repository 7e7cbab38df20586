#version 450
// Paper Fig. 1 steps 2-3: the terrain, lit by the sun attenuated by g_sun
// (eq. 2), with surface shadows from the shadow map, seen through the
// atmosphere: aerial perspective along the view ray, Rayleigh + Mie
// in-scattering and extinction (eq. 1 up to the surface) WITHOUT shadows in
// the medium, as the paper does at this step (the shafts pass subtracts the
// shielded part later).
//
// Surface model (the paper does not give one): Lambertian with albedo a,
//   L_surface = a / pi * I_s g_sun(p) (max(n.l, 0) V(p) + ambient),
// where `ambient` is a constant fraction standing in for skylight.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "gsun_table.glsl"
#include "scatter_volume.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
layout(set = 0, binding = 3) uniform sampler3D scatter_rayleigh;    // scatter_volume.glsl
layout(set = 0, binding = 4) uniform sampler3D scatter_mie;
layout(set = 0, binding = 5) uniform sampler3D scatter_extinction;
layout(location = 0) in vec3 rel_position;
layout(location = 1) in vec3 world_normal;
layout(location = 0) out vec4 out_color;

// The aerial perspective comes from the camera's scattering volume
// (passes/scatter_volume.h): three filtered fetches instead of a 16-step
// integral per fragment (which was ~87 ms of the pass's ~115 at 640x480 on
// lavapipe; measured error of both against the CPU integral at
// tests/terrain_test.cpp).
// 3x3 PCF over hardware-filtered (2x2) compares.
float shadow_visibility(vec3 rel) {
  vec4 c = frame.light_view_proj * vec4(rel, 1.0);
  vec3 p = c.xyz / c.w;
  vec2 uv = p.xy * 0.5 + 0.5;
  vec2 texel = 1.0 / vec2(textureSize(shadow_map, 0));
  float v = 0.0;
  for (int y = -1; y <= 1; ++y)
    for (int x = -1; x <= 1; ++x) v += texture(shadow_map, vec3(uv + vec2(x, y) * texel, p.z));
  return v / 9.0;
}

void main() {
  Atmosphere a = frame.atmo;
  float R = a.ground_radius;
  float h0 = max(frame.camera_altitude, 0.0);
  vec3 up = frame.up, sun = frame.sun_dir;
  float dist = length(rel_position);
  vec3 dir = rel_position / max(dist, 1e-6);
  float mu = dot(dir, up), mu_sun = dot(sun, up), nu = dot(dir, sun);

  vec2 ndc = gl_FragCoord.xy / frame.output_size * 2.0 - 1.0;
  vec3 inscatter = aerial_inscatter(scatter_rayleigh, scatter_mie, frame, ndc, dir, dist);
  vec3 transmittance = aerial_transmittance(scatter_extinction, frame, ndc, dist);

  float h_p = altitude_along_ray(R, h0, mu, dist);
  float mu_s_p = zenith_cosine_along_ray(R + h0, R + h_p, mu_sun, nu, dist);
  vec3 g_sun = gsun_lookup(gsun_table, a, h_p, mu_s_p);
  vec3 n = normalize(world_normal);
  float visibility =
      frame.surface_shadows == SHAFTS_SURFACE_SHADOWS_ON ? shadow_visibility(rel_position) : 1.0;
  float lit = max(dot(n, sun), 0.0) * visibility;
  vec3 surface = frame.terrain_albedo / SHAFTS_PI * a.sun_irradiance * g_sun *
                 (lit + frame.terrain_ambient);

  out_color = vec4((surface * transmittance + inscatter) * frame.pre_exposure, 1.0);  // pre-exposed
}
