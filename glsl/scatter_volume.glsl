// The camera's scattering volume (passes/scatter_volume.h; written by
// scatter_volume.comp): frustum-aligned 3D images of the UNSHADOWED single
// scattering seen from the camera (paper §4, eq. 1-3 at the real,
// altitude-varying densities), read by the terrain's aerial perspective
// (terrain.frag, and shafts_fullvolume_resolve.comp, which takes out what the
// terrain put in) and by the shaft slices' I_v (shafts_slice.frag).
//
// Texel (i, j, k) holds the view ray through normalised device coordinates
//   ndc = -1 + 2 (i, j) / (W - 1, H - 1)   (the screen's edges are texel centres)
// at the distance
//   t_k = far (k / (D - 1))^2              (t_0 = 0: the camera itself)
// with far = frame.scatter_volume_far (passes/scatter_volume.cpp: the
// farthest point any reader asks for). The quadratic spacing puts the depth
// slices where the integrals change fastest (near the camera; as the terrain
// and sky integrators do, scattering.glsl); measured choice of W, H, D at
// passes/scatter_volume.cpp.
//
// What each image holds at (ray, t), all per metre so that each is smooth in
// t down to t = 0 and a linear filter between slices is accurate (an integral
// itself grows like t, i.e. like w^2 in the slice coordinate, which a linear
// filter in w gets 100% wrong in the first slice):
//   scatter_rayleigh  (1/t) \int_0^t g_sun k_r rho_r g_view ds   (no phase, no I_s)
//   scatter_mie       (1/t) \int_0^t g_sun k_m rho_m g_view ds
//   scatter_extinction (1/t) \int_0^t sigma_ext ds, so g_view(t) = exp(-t x)
// The phase functions are applied per pixel (the Mie peak is far narrower
// than a texel for g near 1), and so are I_v's densities and g_sun (the
// density falls e-fold in H_m = 1.2 km of altitude, which a ray can cross
// within one depth slice; shafts_common.glsl, shaft_inscatter_from_volume).
#ifndef SHAFTS_SCATTER_VOLUME_GLSL
#define SHAFTS_SCATTER_VOLUME_GLSL

#include "atmosphere.glsl"

const vec3 kScatterVolumeSize =
    vec3(SHAFTS_SCATTER_VOLUME_WIDTH, SHAFTS_SCATTER_VOLUME_HEIGHT, SHAFTS_SCATTER_VOLUME_DEPTH);

// The normalised device coordinates of texel column (i, j).
vec2 scatter_volume_ndc(ivec2 ij) {
  return -1.0 + 2.0 * vec2(ij) / (kScatterVolumeSize.xy - 1.0);
}

// The distance of depth slice k.
float scatter_volume_distance(FrameUniforms f, int k) {
  float w = float(k) / (kScatterVolumeSize.z - 1.0);
  return f.scatter_volume_far * w * w;
}

// Texture coordinates of the point at distance t along the ray through ndc
// (texel centres at the grid's nodes; beyond `far`, the last slice).
vec3 scatter_volume_coord(FrameUniforms f, vec2 ndc, float t) {
  vec3 node = vec3(clamp(ndc * 0.5 + 0.5, 0.0, 1.0),
                   sqrt(clamp(t / max(f.scatter_volume_far, 1e-30), 0.0, 1.0)));
  return (node * (kScatterVolumeSize - 1.0) + 0.5) / kScatterVolumeSize;
}

// The aerial perspective in front of a surface at distance t along `dir`
// (the pixel at ndc): the in-scattered radiance (not pre-exposed), and g_view.
vec3 aerial_inscatter(sampler3D rayleigh, sampler3D mie, FrameUniforms f, vec2 ndc, vec3 dir,
                      float t) {
  vec3 uvw = scatter_volume_coord(f, ndc, t);
  float nu = dot(dir, f.sun_dir);
  return f.atmo.sun_irradiance * t *
         (rayleigh_phase(nu) * texture(rayleigh, uvw).rgb +
          cornette_shanks_phase(nu, f.atmo.mie_g) * texture(mie, uvw).rgb);
}
vec3 aerial_transmittance(sampler3D extinction, FrameUniforms f, vec2 ndc, float t) {
  return exp(-t * texture(extinction, scatter_volume_coord(f, ndc, t)).rgb);
}

#endif
