#version 450
// Variants (cmake/shader_variants.cmake): clouds_march.frag for a frame
// without terrain, clouds_march_depth.frag (CLOUDS_MARCH_DEPTH 1) hidden
// where the terrain covers the pixel.
// Paper §4.2's cloud model in a fisheye view: the eye-view slices of
// clouds_slice.{vert,frag} need every pixel's ray to cross one set of planes
// in one order, which a hemisphere of rays does not, so here each pixel
// marches its own ray through the volume instead. The light is the same as
// the slices': G_p from the attenuation buffer (cloud_transmittance_to_sun,
// built for this frame by clouds_attenuation.comp), Cornette-Shanks (eq. 6)
// with the scene's Mie g, the ambient term a/(4 pi), and the air's g_sun,
// g_view and in-scattering I_air(0, t) in front of each sample
// (clouds_slice.frag has why the last is there). The output is what the
// slices accumulate: premultiplied radiance, alpha = opacity, pre-exposed,
// composited by cloud_composite.
//
// Quadrature: midpoint rule, one sample per voxel crossed (the step is the
// shortest distance along the ray between two voxel planes of any axis), at
// most kMaxSteps; each sample's opacity is 1 - exp(-sigma dt) (the slab
// taken constant, as a slice does). The air terms vary slowly over a cloud,
// so they are integrated at the ray's entry to and exit from the volume and
// interpolated linearly between (as the slices interpolate them between the
// vertices of a slice polygon that spans the whole box). The march stops
// once the transmittance is below 1e-5: what lies behind adds at most that
// fraction.
//
// Where the terrain covers the pixel (its depth above 0) the clouds are not
// drawn: the fisheye is of the upward hemisphere, in which only the terrain
// near the horizon shows, in front of the clouds.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "atmosphere.glsl"
#include "scattering.glsl"
#include "cloud_attenuation.glsl"
#include "view.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(set = 0, binding = 2) uniform sampler3D density;
layout(set = 0, binding = 3) uniform sampler2DArray attenuation;
#if CLOUDS_MARCH_DEPTH
layout(set = 0, binding = 4) uniform sampler2D scene_depth;
#endif
layout(location = 0) in vec2 ndc;
layout(location = 0) out vec4 out_color;

const int kMaxSteps = 1024;
const int kAirSteps = 48;  // as the slices' per-vertex air integral

// The sunlight reaching the point at distance t along dir through the air,
// times the air's transmittance back to the camera, and the air's own
// in-scattering in front of it (phase functions applied): as
// clouds_slice.vert computes at a slice vertex.
struct Air {
  vec3 sunlight;
  vec3 haze;
};
Air air_at(vec3 dir, float t, float c, float mie_phase) {
  Atmosphere atmo = frame.atmo;
  float R = atmo.ground_radius;
  float h0 = max(frame.camera_altitude, 0.0);
  vec3 up = frame.up, sun = frame.sun_dir;
  float mu = dot(dir, up), mu_sun = dot(sun, up), nu = dot(dir, sun);
  Inscatter air = integrate_inscatter(atmo, gsun_table, h0, mu, mu_sun, nu, t, kAirSteps);
  float h_p = altitude_along_ray(R, h0, mu, t);
  float mu_s_p = zenith_cosine_along_ray(R + h0, R + h_p, mu_sun, nu, t);
  Air a;
  a.sunlight = atmo.sun_irradiance * gsun_lookup(gsun_table, atmo, h_p, mu_s_p) * air.transmittance;
  a.haze = atmo.sun_irradiance * (rayleigh_phase(c) * air.rayleigh + mie_phase * air.mie);
  return a;
}

void main() {
  out_color = vec4(0.0);
  vec3 dir;
  if (!view_direction(frame, ndc, dir)) return;  // outside the fisheye's disk
#if CLOUDS_MARCH_DEPTH
  if (texelFetch(scene_depth, ivec2(gl_FragCoord.xy), 0).r > 0.0) return;  // the terrain
#endif
  // The ray in the volume's unit cube: unit(t) = o + t du.
  vec3 o = cloud_unit(frame, vec3(0.0));
  vec3 du = mat3(frame.cloud_rel_to_unit) * dir;
  float t0 = 0.0, t1 = 1e30;
  for (int k = 0; k < 3; ++k) {
    if (abs(du[k]) < 1e-30) {
      if (o[k] < 0.0 || o[k] > 1.0) return;
      continue;
    }
    float a = -o[k] / du[k], b = (1.0 - o[k]) / du[k];
    t0 = max(t0, min(a, b));
    t1 = min(t1, max(a, b));
  }
  if (!(t1 > t0)) return;

  // One sample per voxel crossed: the ray advances |du_k| n_k voxels of axis
  // k per metre.
  vec3 per_metre = abs(du) * vec3(frame.cloud_voxels);
  float step_len = 1.0 / max(max(per_metre.x, per_metre.y), max(per_metre.z, 1e-30));
  int steps = int(min(ceil((t1 - t0) / step_len), float(kMaxSteps)));
  float dt = (t1 - t0) / float(steps);

  float c = dot(dir, frame.sun_dir);
  float mie_phase = cornette_shanks_phase(c, frame.atmo.mie_g);
  Air near = air_at(dir, t0, c, mie_phase), far = air_at(dir, t1, c, mie_phase);

  vec3 radiance = vec3(0.0);
  float transmittance = 1.0;
  for (int i = 0; i < steps; ++i) {
    float t = t0 + (float(i) + 0.5) * dt;
    vec3 unit = o + t * du;
    float sigma = textureLod(density, cloud_texture_coord(frame, unit), 0.0).r;
    if (!(sigma > 0.0)) continue;
    float alpha = 1.0 - exp(-sigma * dt);
    float w = (t - t0) / (t1 - t0);
    vec3 sunlight = mix(near.sunlight, far.sunlight, w);
    vec3 haze = mix(near.haze, far.haze, w);
    float g = cloud_transmittance_to_sun(attenuation, frame, t * dir).r;
    radiance += transmittance * alpha * (sunlight * (mie_phase * g + frame.cloud_ambient) + haze);
    transmittance *= 1.0 - alpha;
    if (transmittance < 1e-5) break;
  }
  out_color = vec4(radiance * frame.pre_exposure, 1.0 - transmittance);  // pre-exposed
}
