#version 450
// Paper §4.2 (Fig. 1 step 4b, Fig. 2(b)): one eye-view slice of the cloud.
// The fragment at rel on slice plane k stands for slab k along its view ray,
// of length dt = dd / |dot(dir, s)| with extinction sigma (the volume at rel,
// taken constant over the slab), and adds, premultiplied,
//   alpha = 1 - exp(-sigma dt)                     (what it hides behind it)
//   C     = alpha [ g_view I_s g_sun (F_cs(theta) G + a/(4 pi)) + I_air(0, t) ]
// where
// - F_cs is Cornette-Shanks (eq. 6) with the scene's Mie g; clouds scatter
//   what they extinguish (single-scattering albedo 1, water droplets);
// - G is G_p at the slab's centre: G at its sun-side boundary (attenuation
//   layer k - 1, or 1 for k = 0) times this slab's own half, exp(-sigma dl/2);
// - a/(4 pi) (cloud_ambient) is the paper's constant ambient term (§7) for
//   multiple scattering: a fraction a of the sunlight reaching the cloud,
//   scattered isotropically, not shadowed;
// - g_view, g_sun and I_air (the air's own in-scattering between the camera
//   and the point, eq. 1 without shadows) come per vertex (clouds_slice.vert).
//   I_air is there because the background (sky or terrain) already holds the
//   whole ray's in-scattering and the cloud's alpha hides all of it; swapping
//   the order of integration, int (T_c(t) - T_c(D)) dI_air(t) =
//   int T_c(u) sigma(u) I_air(0, u) du, so giving back the air in front of
//   each slab restores exactly the haze in front of the cloud.
// The eye-view compositing (passes/clouds.cpp) is over, back to front, or
// under, front to back, into an RGBA32F buffer; alpha is opacity.
// Output is pre-exposed (pre_exposure) like every radiance image.
//
// With CLOUDS_VIEW_MOMENTS 1 (the variant clouds_slice_moments.frag, cmake/
// shader_variants.cmake: a frame with clouds
// and slice-based shafts) the fragment also adds the slab's view optical-depth
// moments to a second attachment (glsl/cloud_view_moments.glsl), which the
// shafts read for the clouds' view transmittance.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "atmosphere.glsl"
#include "cloud_attenuation.glsl"
#include "cloud_view_moments.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 2) uniform sampler3D density;
layout(set = 0, binding = 3) uniform sampler2DArray attenuation;
layout(location = 0) in vec3 rel_position;
layout(location = 1) in vec3 unit_position;
layout(location = 2) in vec2 sun_uv;
layout(location = 3) in vec3 sunlight;  // I_s g_sun g_view
layout(location = 4) in vec3 air_rayleigh;
layout(location = 5) in vec3 air_mie;
layout(location = 6) flat in int slice;
layout(location = 0) out vec4 out_color;
#if CLOUDS_VIEW_MOMENTS
layout(location = 1) out vec4 out_moments;  // cloud_view_moments.glsl
#endif

void main() {
  float sigma = textureLod(density, cloud_texture_coord(frame, unit_position), 0.0).r;
  if (!(sigma > 0.0)) discard;  // nothing here: leave the buffer as it is (exactly)

  vec3 dir = normalize(rel_position);
  vec3 s = frame.cloud_slice_normal;
  // Grazing rays (|dot| -> 0) would cross a slab over an unbounded length;
  // 1e-3 bounds it at 1000 dd (the slicing keeps visible rays far from it).
  float dt = frame.cloud_slab_thickness / max(abs(dot(dir, s)), 1e-3);
  float x = sigma * dt;
  // 1 - e^{-x}: for tiny x this loses its relative digits but not its
  // absolute ones (< 1e-7), and such a slab adds nothing visible; the stable
  // one_minus_exp_neg_over_x costs a fifth of this pass on lavapipe.
  float alpha = 1.0 - exp(-x);

  float g = slice > 0 ? textureLod(attenuation, vec3(sun_uv, float(slice - 1)), 0.0).r : 1.0;
  g *= exp(-0.5 * sigma * frame.cloud_slab_light_path);

  vec3 sun = frame.sun_dir;
  float c = dot(dir, sun);
  float mie_phase = cornette_shanks_phase(c, frame.atmo.mie_g);
  vec3 cloud = sunlight * (mie_phase * g + frame.cloud_ambient);
  vec3 haze = frame.atmo.sun_irradiance * (rayleigh_phase(c) * air_rayleigh + mie_phase * air_mie);
  out_color = vec4(alpha * (cloud + haze) * frame.pre_exposure, alpha);  // pre-exposed
#if CLOUDS_VIEW_MOMENTS
  out_moments = cloud_view_moments(frame, x, alpha, length(rel_position), dt);
#endif
}
