#version 450
// The epipolar method's sample march (passes/epipolar.h): one thread per
// sample (x: line, y: sample); the ones the coordinates pass marked
// (epipolar_coords.comp) march their view ray (epipolar_march.glsl) to their
// ray end and store what the shadows remove there, Rayleigh and Mie apart,
// per metre of the ray end clamped to pc.far (as the froxels' nodes hold it,
// froxel_integrate.comp: it varies less between samples at different depths
// than the integral). The others store zero: they are interpolated next.
// Variants (cmake/shader_variants.cmake): epipolar_march{,_clouds}{,_trees}.comp
// (SHAFTS_CLOUDS, SHAFTS_EPIPOLAR_TREES: the march classified by the min/max
// trees, epipolar_march.glsl).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
layout(set = 0, binding = 3) uniform sampler2D epipolar_coords;   // epipolar_coords.comp
layout(set = 0, binding = 4, rgba32f) uniform writeonly image2D march_rayleigh;
layout(set = 0, binding = 5, rgba32f) uniform writeonly image2D march_mie;
#if SHAFTS_CLOUDS
layout(set = 0, binding = 6) uniform sampler2DArray cloud_attenuation;
layout(set = 0, binding = 7) uniform sampler3D cloud_density;
#include "cloud_attenuation.glsl"
#endif
#if SHAFTS_EPIPOLAR_TREES
// The min/max trees (epipolar_tree.comp), after the other inputs.
layout(set = 0, binding = 6 + 2 * SHAFTS_CLOUDS) uniform sampler2D epipolar_tree;
#endif
layout(push_constant, std430) uniform EpipolarPushBlock { EpipolarPush pc; };  // shared_types.h
#include "shafts_common.glsl"
#include "epipolar_march.glsl"

void main() {
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);  // (line, sample)
  if (id.x >= int(pc.lines) || id.y >= int(pc.samples)) return;
  vec4 c = texelFetch(epipolar_coords, id, 0);
  vec3 rayleigh = vec3(0.0), mie = vec3(0.0);
  uint decided = 0u;
  if (c.a > 1.5) {
    vec3 dir = perspective_direction(frame, shaft_ndc(c.xy, frame));
    epipolar_missing(uint(id.x), dir, c.z, rayleigh, mie, decided);
    float t = clamp(c.z, 1e-3, pc.far);
    rayleigh /= t;
    mie /= t;
  }
  // Alpha: the steps the min/max trees decided (read by the tests, not the method).
  imageStore(march_rayleigh, id, vec4(rayleigh, float(decided)));
  imageStore(march_mie, id, vec4(mie, 0.0));
}
