#version 450
// The froxel method's front-to-back integration (passes/froxel.h; grid layout
// in froxel.glsl): one thread per column of cells accumulates what the
// shadows remove from the camera to each node,
//   S(t_{k+1}) = S(t_k) + e^{-tau(t_k)} cell_k,   tau(t_{k+1}) = tau(t_k) + tau_k,
// and stores S(t_k) / t_k, the mean per metre (as the scattering volume does,
// scatter_volume.glsl: S grows like t, i.e. like w^2 in the depth coordinate,
// which a linear filter in w gets wrong near the camera; S / t is constant in
// a homogeneous medium). Node 0 (t = 0) takes the first cell's mean.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler3D cell_rayleigh;
layout(set = 0, binding = 1) uniform sampler3D cell_mie;
layout(set = 0, binding = 2) uniform sampler3D cell_extinction;
layout(set = 0, binding = 3, rgba32f) uniform writeonly image3D froxel_rayleigh;
layout(set = 0, binding = 4, rgba32f) uniform writeonly image3D froxel_mie;
layout(push_constant, std430) uniform FroxelPushBlock { FroxelPush pc; };  // shared_types.h
#include "froxel.glsl"

void main() {
  ivec2 ij = ivec2(gl_GlobalInvocationID.xy);
  if (ij.x >= int(pc.width) || ij.y >= int(pc.height)) return;
  vec3 rayleigh = vec3(0.0), mie = vec3(0.0), tau = vec3(0.0);
  for (uint k = 0u; k < pc.depth; ++k) {
    ivec3 c = ivec3(ij, int(k));
    vec3 g_view = exp(-tau);
    rayleigh += g_view * texelFetch(cell_rayleigh, c, 0).rgb;
    mie += g_view * texelFetch(cell_mie, c, 0).rgb;
    tau += texelFetch(cell_extinction, c, 0).rgb;
    float inv_t = 1.0 / max(froxel_distance(k + 1u), 1e-30);
    if (k == 0u) {
      imageStore(froxel_rayleigh, ivec3(ij, 0), vec4(rayleigh * inv_t, 0.0));
      imageStore(froxel_mie, ivec3(ij, 0), vec4(mie * inv_t, 0.0));
    }
    imageStore(froxel_rayleigh, ivec3(ij, int(k) + 1), vec4(rayleigh * inv_t, 0.0));
    imageStore(froxel_mie, ivec3(ij, int(k) + 1), vec4(mie * inv_t, 0.0));
  }
}
