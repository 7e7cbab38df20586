// The cloud volume and the attenuation buffer (paper §4.2, Fig. 1 steps
// 4a/4b, Fig. 2(b)): shared by the cloud passes (clouds_attenuation.comp,
// clouds_slice.{vert,frag}) and by every later pass that needs G_p, the
// transmittance of the clouds between the sun and a point (the shafts, §5,
// eq. 7). Include after shared_types.h.
//
// Slicing (passes/clouds.h has the why): the box's extent along the unit slice
// normal s, [d_max - N dd, d_max] with d = dot(rel, s), is cut into N slabs of
// thickness dd. Slab k (k = 0 nearest the sun) spans
//   d in [d_max - (k + 1) dd, d_max - k dd],  its slice plane at its centre
//   d_k = d_max - (k + 0.5) dd.
// Boundary j is the plane d = d_max - j dd (j = 0 .. N).
//
// The attenuation buffer is a 2D array image (R16F, r = G, the cloud
// transmittance; clouds are grey, so one channel: passes/clouds.cpp), indexed by the sun's orthographic view
// (cloud_sun_view: each texel is one sun ray, parallel to -sun_dir) and by
// boundary: layer j - 1 holds G at boundary j, i.e. after the light has crossed
// slabs 0 .. j - 1 (at boundary 0, the sun side of the box, G = 1 and nothing
// is stored). Layer N - 1 is the transmittance through the whole box, which is
// G for every point beyond the cloud along its sun ray.
#ifndef SHAFTS_CLOUD_ATTENUATION_GLSL
#define SHAFTS_CLOUD_ATTENUATION_GLSL

// The unit-cube coordinates of a camera-relative point.
vec3 cloud_unit(FrameUniforms f, vec3 rel) { return (f.cloud_rel_to_unit * vec4(rel, 1.0)).xyz; }

bool cloud_inside(vec3 unit) {
  return all(greaterThanEqual(unit, vec3(0.0))) && all(lessThanEqual(unit, vec3(1.0)));
}

// Texture coordinates in the density texture, which has one voxel of zeros
// on every side (passes/clouds.cpp, padded_cloud_density): with clamp-to-edge
// filtering that is the CPU's "voxels beyond the edges count as zero"
// (engine/scene/volume.h) without a border-colour sampler.
vec3 cloud_texture_coord(FrameUniforms f, vec3 unit) {
  vec3 n = vec3(f.cloud_voxels);
  return (unit * n + 1.0) / (n + 2.0);
}

// The attenuation buffer's (u, v) of a camera-relative point.
vec2 cloud_sun_uv(FrameUniforms f, vec3 rel) { return (f.cloud_sun_view * vec4(rel, 1.0)).xy; }

// G_p (paper §4.2): the transmittance of the clouds from the sun to the
// camera-relative point rel_pos, in [0, 1]; 1 where no cloud lies between
// (outside the sun's view of the box, or on the sun side of it). Between
// boundaries it is interpolated linearly; across sun rays bilinearly (the
// sampler: linear filtering, clamp to edge). `attenuation` is
// CloudOutputs::attenuation, read with Access::SampledFragment or
// Access::SampledCompute. Only in a frame with clouds (f.cloud_slice_count > 0).
vec3 cloud_transmittance_to_sun(sampler2DArray attenuation, FrameUniforms f, vec3 rel_pos) {
  float n = float(f.cloud_slice_count);
  if (!(n > 0.0)) return vec3(1.0);
  vec2 uv = cloud_sun_uv(f, rel_pos);
  if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) return vec3(1.0);
  float x = (f.cloud_d_max - dot(rel_pos, f.cloud_slice_normal)) / f.cloud_slab_thickness;
  if (!(x > 0.0)) return vec3(1.0);  // the sun side of the box
  x = min(x, n);
  float j0 = min(floor(x), n - 1.0);  // boundaries j0 and j0 + 1 bracket x
  float w = x - j0;
  float g0 = j0 < 0.5 ? 1.0 : textureLod(attenuation, vec3(uv, j0 - 1.0), 0.0).r;
  float g1 = textureLod(attenuation, vec3(uv, j0), 0.0).r;
  return vec3(clamp(mix(g0, g1, w), 0.0, 1.0));
}

#endif
