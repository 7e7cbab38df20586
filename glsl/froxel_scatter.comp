#version 450
// The froxel method's cells (passes/froxel.h; grid layout in froxel.glsl):
// one thread per cell integrates, at pc.samples midpoints of its part of the
// ray, the single scattering the shadows remove,
//   (1 - V G_p) g_sun k rho   (Rayleigh and Mie apart, without phase: the
//                              phases are applied per pixel, froxel_apply.comp)
// each sample weighted dt (1 - e^{-x}) / x e^{-tau} for the extinction from
// the cell's near end, and the cell's optical depth (air and, with clouds,
// the cloud density: the buffer holds the air behind a cloud only through the
// cloud's view transmittance). V is the terrain's shadow map, G_p the clouds'
// attenuation buffer (paper §4.2), both sampled per sample point
// (shafts_shadowed_sample.glsl, shared with epipolar sampling's marches).
// Variants (cmake/shader_variants.cmake): froxel_scatter.comp and
// froxel_scatter_clouds.comp (SHAFTS_CLOUDS 1).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
layout(set = 0, binding = 3, rgba32f) uniform writeonly image3D cell_rayleigh;
layout(set = 0, binding = 4, rgba32f) uniform writeonly image3D cell_mie;
layout(set = 0, binding = 5, rgba32f) uniform writeonly image3D cell_extinction;
#if SHAFTS_CLOUDS
layout(set = 0, binding = 6) uniform sampler2DArray cloud_attenuation;
layout(set = 0, binding = 7) uniform sampler3D cloud_density;
#include "cloud_attenuation.glsl"
#endif
layout(push_constant, std430) uniform FroxelPushBlock { FroxelPush pc; };  // shared_types.h
#include "shafts_common.glsl"
#include "froxel.glsl"
#include "shafts_shadowed_sample.glsl"

void main() {
  ivec3 c = ivec3(gl_GlobalInvocationID);
  if (c.x >= int(pc.width) || c.y >= int(pc.height) || c.z >= int(pc.depth)) return;
  vec3 dir;
  view_direction(frame, froxel_ndc(c.xy), dir);
  float t0 = froxel_distance(uint(c.z)), t1 = froxel_distance(uint(c.z) + 1u);
  float dt = (t1 - t0) / float(pc.samples);
  vec3 tau = vec3(0.0), rayleigh = vec3(0.0), mie = vec3(0.0);
  for (uint s = 0u; s < pc.samples; ++s)
    shadowed_scatter_sample(dir, t0 + (float(s) + 0.5) * dt, dt, tau, rayleigh, mie);
  imageStore(cell_rayleigh, c, vec4(rayleigh, 0.0));
  imageStore(cell_mie, c, vec4(mie, 0.0));
  imageStore(cell_extinction, c, vec4(tau, 0.0));
}
