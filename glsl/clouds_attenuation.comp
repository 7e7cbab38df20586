#version 450
// Paper §4.2 (Fig. 1 step 4a): the attenuation buffer. One invocation per sun
// ray (texel of the sun's orthographic view) walks the N slice planes from
// the sun side and, for each slab k, takes the slab's extinction at the ray's
// point on the slice plane, sigma_k (the same point the eye-view slice k
// shades there), over the slab's length along the light,
// dl = dd / dot(sun, s):
//   G_{k+1} = G_k exp(-sigma_k dl),  G_0 = 1,  layer k <- G_{k+1}.
// That is the paper's per-slice "update the attenuation buffer with the
// slice's extinction" for all slices at once: the update of slab k depends
// only on the density, never on the eye view, so one pass computes every layer
// before the eye-view slices read them (passes/clouds.h). Layout and
// indexing: glsl/cloud_attenuation.glsl.
//
// Opaque media: exp(-x) of a huge x is exactly 0 in float, and 0 stays 0, so
// the buffer saturates cleanly (no NaN, no negative); the R16F store of a
// value in [0, 1] cannot overflow.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "cloud_attenuation.glsl"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler3D density;
layout(set = 0, binding = 2, r16f) uniform writeonly image2DArray attenuation;

void main() {
  ivec3 size = imageSize(attenuation);
  ivec2 texel = ivec2(gl_GlobalInvocationID.xy);
  if (texel.x >= size.x || texel.y >= size.y) return;
  vec2 uv = (vec2(texel) + 0.5) / vec2(size.xy);
  // A point of this texel's sun ray (sun-view z = 0), then the ray's point on
  // slice plane 0, x_0 = p0 - sun (dot(p0, s) - d_0) / dot(sun, s); each next
  // plane is dl further from the sun, and the unit-cube coordinates are affine
  // along the ray: unit_k = unit_0 + k du.
  vec3 p0 = (frame.cloud_sun_view_inv * vec4(uv, 0.0, 1.0)).xyz;
  vec3 sun = frame.sun_dir;
  vec3 s = frame.cloud_slice_normal;
  float dd = frame.cloud_slab_thickness;
  float dl = frame.cloud_slab_light_path;
  int n = int(frame.cloud_slice_count);
  float d0 = frame.cloud_d_max - 0.5 * dd;
  vec3 x0 = p0 - sun * ((dot(p0, s) - d0) / dot(sun, s));  // dot(sun, s) >= 1/sqrt(2)
  vec3 unit0 = cloud_unit(frame, x0);
  vec3 du = mat3(frame.cloud_rel_to_unit) * (-sun * dl);
  float g = 1.0;
  for (int k = 0; k < n; ++k) {
    vec3 unit = unit0 + float(k) * du;
    // Only inside the box, as the eye-view slices (which are cut to it).
    if (cloud_inside(unit)) {
      float sigma = textureLod(density, cloud_texture_coord(frame, unit), 0.0).r;
      g *= exp(-sigma * dl);
    }
    imageStore(attenuation, ivec3(texel, k), vec4(g));
  }
}
