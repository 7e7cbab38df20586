#version 450
// The fragment stage of one sampling slice (paper §5, Fig. 3), shared by the
// subtract and full-volume methods and their cloud variants, compiled as
// shafts_subtract{,_clouds}.frag and shafts_fullvolume{,_clouds}.frag with
// SHAFTS_FULLVOLUME and SHAFTS_CLOUDS (cmake/shader_variants.cmake).
//
// The pixel's view ray meets slice k at t_k = D_k / dot(n, dir), and the
// slab of slice k (thickness dD_k along n, the midpoint rule) covers
//   [t_k - dt/2, t_k + dt/2] with dt = dD_k / dot(n, dir)
// of the ray: Delta t_k of eq. 7 "follows from the slice spacing and the
// ray's angle to the slice normal". The slab is cut where the ray ends (the
// terrain, or for the sky the ground sphere or the top of the atmosphere:
// shafts_ray_end.comp) and sampled at the middle of what is left (or, with
// interleaved offsets, at the pixel's offset into it: shafts_interleave.glsl),
// so the last slab in front of a surface counts only the part in front of it
// and takes V there, not behind the surface.
//
// Subtract (eq. 7): out = (1 - G_p V) I_v(t) Delta t, summed (ADD into the
// RGBA16F shafts_shielded for subtract, the RGBA32F shafts_accum for
// subtract32) and taken off the buffer by shafts_resolve.comp, or removed
// by the blend itself (REVERSE_SUBTRACT into hdr: subtract_inplace).
// Full volume (Dobashi et al. 2002): out = G_p V I_v(t) Delta t with the real
// density, summed in fp32 (ADD) to replace the buffer's unshadowed
// in-scattering (shafts_fullvolume_resolve.comp).
// Pre-exposed like every radiance in the offscreen buffer (pre_exposure); alpha 0
// leaves the buffer's alpha alone (at a reduced shaft scale alpha carries the
// part beyond the nearest ray end, see main).
//
// With clouds, the buffer this step corrects already has the clouds
// composited over it: the in-scattering at t reached the eye only through the
// clouds' view transmittance T_c(t) (glsl/cloud_view_moments.glsl, rebuilt
// from the moments the cloud_slices pass summed), so what it holds of the air
// is int T_c i dt. Hence, per sample:
//   subtract:    out = T_c (1 - G_p V) I_v Delta t  (without T_c, the shadow
//                behind a cloud was subtracted at full strength: cumulus,
//                320x180, 644 pixels clamped at zero);
//   full volume: out = (1 - T_c (1 - G_p V)) I_v Delta t. Its resolve takes
//                out the whole unshadowed int i dt (shafts_fullvolume_resolve),
//                of which the buffer holds only int T_c i dt; the slices give
//                back the part the cloud hid, int (1 - T_c) i dt, with the lit
//                part, int T_c G_p V i dt, in the same sum.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
layout(set = 0, binding = 3) uniform sampler2D ray_end;  // shafts_ray_end.comp
#if SHAFTS_CLOUDS
layout(set = 0, binding = 4) uniform sampler2DArray cloud_attenuation;
layout(set = 0, binding = 5) uniform sampler2D cloud_view_moments_image;  // cloud_view_moments.glsl
#include "cloud_attenuation.glsl"
#include "cloud_view_moments.glsl"
layout(set = 0, binding = 6) uniform sampler3D scatter_extinction;  // scatter_volume.glsl
#else
layout(set = 0, binding = 4) uniform sampler3D scatter_extinction;
#endif
#include "shafts_common.glsl"
#include "shafts_interleave.glsl"
#include "shafts_slice.glsl"

#if !SHAFTS_FULLVOLUME
// I_v's densities for the subtraction, SHAFTS_DENSITY_CONSTANT or
// SHAFTS_DENSITY_LOCAL, fixed when the pipeline is made (one pipeline per
// mode: passes/shafts.cpp, slice_pipeline). A specialization constant, not a
// uniform: lavapipe evaluates both sides of a branch on a uniform for every
// fragment, so the constant mode paid for the local mode's quadrature too.
// The full-volume baseline always takes the real density.
layout(constant_id = SHAFTS_SPEC_SHAFT_DENSITY) const uint kShaftDensity = SHAFTS_DENSITY_CONSTANT;
const bool kLocalDensity = kShaftDensity == SHAFTS_DENSITY_LOCAL;
#else
const bool kLocalDensity = true;
#endif
// Where the slab is sampled (SHAFTS_SLICE_OFFSETS_*, glsl/shafts_interleave.glsl),
// likewise fixed per pipeline; the full-volume baseline keeps the midpoint.
layout(constant_id = SHAFTS_SPEC_SLICE_OFFSETS) const uint kSliceOffsets =
    SHAFTS_SLICE_OFFSETS_MIDPOINT;
// Whether I_v includes g_view (SHAFTS_VIEW_ATTENUATION_*), likewise fixed per pipeline.
layout(constant_id = SHAFTS_SPEC_VIEW_ATTENUATION) const uint kViewAttenuation =
    SHAFTS_VIEW_ATTENUATION_ON;

// I_v at distance t. At the real density with g_view (the default) from the
// camera's scattering volume: one 3D fetch, where the 16-point quadrature of
// shaft_inscatter cost ~30% of the pass (valley, n = 54). Its accuracy
// against the quadrature: README.md ("The camera's scattering volume").
// The full-volume baseline keeps the quadrature: its slices reach ~1000 km,
// where the altitude at a given distance changes by kilometres per degree of
// the view ray's elevation and the volume's 2D grid is too coarse (measured:
// camera at 8 km, relative RMSE 0.20 from a 32 x 32 grid, 0.021 from 128 x
// 128, against 0.0039 with the quadrature; tests/shafts_test.cpp,
// ShaftFullVolumeInDeepViewVolumes).
vec3 slice_inscatter(vec2 ndc, vec3 dir, float t) {
  if (!bool(SHAFTS_FULLVOLUME) && kLocalDensity && kViewAttenuation == SHAFTS_VIEW_ATTENUATION_ON)
    return shaft_inscatter_from_volume(gsun_table, scatter_extinction, frame, ndc, dir, t);
  return shaft_inscatter(gsun_table, frame, dir, t, kLocalDensity,
                         kViewAttenuation == SHAFTS_VIEW_ATTENUATION_ON);
}

layout(location = 0) out vec4 out_color;

void main() {
  // The pixel -> NDC mapping of the target the slices draw into: the ray-end
  // image is that target's size (the output's, or at a reduced shaft scale the
  // reduced one, passes/shafts_reduced.h). At full scale this is exactly
  // shaft_ndc's frame.output_size, so the images do not change.
  vec2 target_size = vec2(textureSize(ray_end, 0));
  vec2 ndc = gl_FragCoord.xy / target_size * 2.0 - 1.0;
  vec3 dir = perspective_direction(frame, ndc);  // shafts are drawn in perspective views only
  float c = dot(frame.shaft_normal, dir);
  if (!(c > 1e-4)) discard;  // a ray (nearly) parallel to the slices never meets them
  float dt = pc.thickness / c;
  float tk = pc.plane_distance / c;
  vec2 end = texelFetch(ray_end, ivec2(gl_FragCoord.xy), 0).rg;
  float t_end = end.r;
  float t0 = max(tk - 0.5 * dt, 0.0);
  float t1 = min(tk + 0.5 * dt, t_end);
  if (!(t1 > t0)) discard;
  float t = shaft_slab_sample(t0, t1, ivec2(gl_FragCoord.xy), kSliceOffsets);
  vec3 rel = dir * t;
  vec3 lit = vec3(shaft_visibility(shadow_map, frame, rel));  // V
  float view_t = 1.0;  // T_c(t), the clouds' view transmittance from the camera
#if SHAFTS_CLOUDS
  lit *= cloud_transmittance_to_sun(cloud_attenuation, frame, rel);  // G_p
  view_t = cloud_view_transmittance(
      frame,
      texelFetch(cloud_view_moments_image,
                 // the full-resolution pixel under this fragment's centre (the
                 // ratio is exactly 1 at full scale)
                 ivec2(gl_FragCoord.xy * (vec2(textureSize(cloud_view_moments_image, 0)) /
                                          target_size)),
                 0)
          .rgb,
      t);
#endif
#if SHAFTS_FULLVOLUME
#if SHAFTS_CLOUDS
  vec3 weight = 1.0 - view_t * (1.0 - lit);  // T_c G_p V + (1 - T_c)
#else
  vec3 weight = lit;
#endif
  if (!any(greaterThan(weight, vec3(0.0)))) discard;
  vec3 radiance = weight * slice_inscatter(ndc, dir, t);
#else
  vec3 shield = view_t * (1.0 - lit);
  if (!any(greaterThan(shield, vec3(0.0)))) discard;
  vec3 radiance = shield * slice_inscatter(ndc, dir, t);
#endif
  vec3 shielded = radiance * ((t1 - t0) * frame.pre_exposure);
  float far_part = 0.0;
#if !SHAFTS_FULLVOLUME
  // At a reduced shaft scale (passes/shafts_reduced.h) the ray ends are the
  // farthest (r) and nearest (g) of the pixels a texel covers; alpha sums
  // the green of what lies beyond the nearest, for the upsample to take off
  // in proportion for pixels whose ray ends sooner (shafts_upsample.comp).
  // At full scale, and in the full-volume baseline, alpha stays 0.
  if (any(notEqual(target_size, frame.output_size)))
    far_part = shielded.g * clamp((t1 - max(t0, end.g)) / (t1 - t0), 0.0, 1.0);
#endif
  out_color = vec4(shielded, far_part);
}
