#version 450
// The camera's scattering volume (passes/scatter_volume.h; layout and
// contents in scatter_volume.glsl): one thread per texel column marches its
// view ray from the camera through the depth slices, integrating eq. 1's
// Rayleigh and Mie in-scattering without phase functions and eq. 3's optical
// depth at the real densities, with g_sun (eq. 2) from the table, and stores
// every slice. Between two slices SHAFTS_SCATTER_VOLUME_SUBSTEPS midpoint
// segments, each integrated exactly for constant extinction as in
// scattering.glsl (integrate_inscatter), whose errata it shares (Mie
// extinction in g_view; eq. 4's bracket).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "atmosphere.glsl"
#include "gsun_table.glsl"
#include "scatter_volume.glsl"
#include "view.glsl"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(set = 0, binding = 2, rgba32f) uniform writeonly image3D scatter_rayleigh;
layout(set = 0, binding = 3, rgba32f) uniform writeonly image3D scatter_mie;
layout(set = 0, binding = 4, rgba32f) uniform writeonly image3D scatter_extinction;

void main() {
  ivec2 ij = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(ij, ivec2(kScatterVolumeSize.xy)))) return;
  vec2 ndc = scatter_volume_ndc(ij);
  if (frame.projection == SHAFTS_PROJECTION_FISHEYE && length(ndc) > 1.0)
    ndc /= length(ndc);  // outside the disk: its rim, so a filter across the rim stays smooth
  vec3 dir;
  view_direction(frame, ndc, dir);

  Atmosphere a = frame.atmo;
  float R = a.ground_radius, h0 = max(frame.camera_altitude, 0.0);
  float mu = dot(dir, frame.up), mu_sun = dot(frame.sun_dir, frame.up), nu = dot(dir, frame.sun_dir);
  // At t = 0 the means per metre are the camera's own values.
  vec3 g0 = gsun_lookup(gsun_table, a, h0, mu_sun);
  imageStore(scatter_rayleigh, ivec3(ij, 0), vec4(g0 * a.rayleigh_scattering * rayleigh_density(a, h0), 0.0));
  imageStore(scatter_mie, ivec3(ij, 0), vec4(g0 * (a.mie_scattering * mie_density(a, h0)), 0.0));
  imageStore(scatter_extinction, ivec3(ij, 0), vec4(extinction_coefficient(a, h0), 0.0));

  vec3 rayleigh = vec3(0.0), mie = vec3(0.0), tau = vec3(0.0);
  float prev = 0.0;
  for (int k = 1; k < SHAFTS_SCATTER_VOLUME_DEPTH; ++k) {
    float t_k = scatter_volume_distance(frame, k);
    float t_prev = prev;
    for (int s = 1; s <= SHAFTS_SCATTER_VOLUME_SUBSTEPS; ++s) {
      float t = mix(t_prev, t_k, float(s) / float(SHAFTS_SCATTER_VOLUME_SUBSTEPS));
      float dt = t - prev, tm = 0.5 * (prev + t);
      prev = t;
      // Below the ground sphere the air keeps the ground's density: no
      // reader asks for a point there (the terrain lies above the sphere and
      // the slices end at it), but the filter between two depth slices reads
      // the next slice's mean, and with exp(-h / H) at h < 0 a ray that goes
      // steeply into the ground gained e^11 times the ground's Mie density
      // within one slice (from space, where depth slices are ~29 km apart at
      // the terrain: tests/terrain_test.cpp, AerialPerspectiveOfTerrainFromSpace*).
      // Stopping the integral at the ground instead leaves a kink in the next
      // slice's mean that is worse to interpolate across than a continuation
      // at constant density (cameras a few km up lose most).
      float h = max(altitude_along_ray(R, h0, mu, tm), 0.0);
      float mu_s = zenith_cosine_along_ray(R + h0, R + h, mu_sun, nu, tm);
      vec3 g_sun = gsun_lookup(gsun_table, a, h, mu_s);
      vec3 x = extinction_coefficient(a, h) * dt;
      vec3 seg = exp(-tau) * dt *
                 vec3(one_minus_exp_neg_over_x(x.r), one_minus_exp_neg_over_x(x.g),
                      one_minus_exp_neg_over_x(x.b));
      rayleigh += g_sun * a.rayleigh_scattering * rayleigh_density(a, h) * seg;
      mie += g_sun * (a.mie_scattering * mie_density(a, h)) * seg;
      tau += x;
    }
    float inv_t = 1.0 / max(t_k, 1e-30);
    imageStore(scatter_rayleigh, ivec3(ij, k), vec4(rayleigh * inv_t, 0.0));
    imageStore(scatter_mie, ivec3(ij, k), vec4(mie * inv_t, 0.0));
    imageStore(scatter_extinction, ivec3(ij, k), vec4(tau * inv_t, 0.0));
  }
}
