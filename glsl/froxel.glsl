// The froxel method's grid (passes/froxel.h; the volumetric fog of Wronski
// 2014 and Hillaire 2015): frustum-aligned cells of the in-scattering the
// shadows take out of each view ray, shared by froxel_scatter.comp (the
// cells), froxel_integrate.comp (front to back) and froxel_apply.comp (one
// filtered fetch per pixel). The sizes come in FroxelPush (shared_types.h);
// the including shader declares the push block `pc`.
//
// Node (i, j, k) lies on the view ray through normalised device coordinates
//   ndc = -1 + 2 (i, j) / (width - 1, height - 1)   (the screen's edges are nodes)
// at the distance
//   t_k = far (k / depth)^2,  k = 0 .. depth       (t_0 = 0: the camera)
// as in the camera's scattering volume (scatter_volume.glsl), whose spacing
// it shares: the cells are shortest near the camera, where a shadow's edge
// covers the most pixels. Cell k is the part of the ray in [t_k, t_{k+1}].
// `far` is the farthest point where a shadow is possible (passes/froxel.cpp):
// beyond it nothing is missing, so a ray ending farther reads the last node.
#ifndef SHAFTS_FROXEL_GLSL
#define SHAFTS_FROXEL_GLSL

vec2 froxel_ndc(ivec2 ij) { return -1.0 + 2.0 * vec2(ij) / vec2(pc.width - 1u, pc.height - 1u); }

float froxel_distance(uint k) {
  float w = float(k) / float(pc.depth);
  return pc.far * w * w;
}

// Texture coordinates of the point at distance t (clamped to [0, far]) along
// the ray through ndc in the integrated grid (depth + 1 nodes), texel centres
// at the nodes.
vec3 froxel_coord(vec2 ndc, float t) {
  vec3 size = vec3(pc.width, pc.height, pc.depth + 1u);
  vec3 node = vec3(clamp(ndc * 0.5 + 0.5, 0.0, 1.0), sqrt(clamp(t / pc.far, 0.0, 1.0)));
  return (node * (size - 1.0) + 0.5) / size;
}

#endif
