#version 450
// Paper §5: one sampling slice (passes/shafts.cpp). The polygon comes from the
// push constants; vertex i of the fan's triangle j is polygon vertex
// 0, j + 1, j + 2. The fragment shader finds the point on the pixel's view
// ray from the plane's distance itself; the depth written here only serves
// the depth test against the terrain (slice_pipeline): each vertex lies at
// the reverse-Z depth of its ray's crossing with the slab's FRONT face,
// D_k - dD_k / 2, so a fragment is culled only where the whole slab is
// behind the terrain (the fragment shader's own cut at the ray's end keeps
// the part of a slab in front of it). A plane's depth n / z_view is affine in
// screen space, so w = 1 interpolates it exactly.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "shafts_slice.glsl"
#include "view.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
// SHAFTS_SLICE_DEPTH_INDEX: the slices are tested against the cull mask
// (passes/shafts_cull.h) instead, at the depth that names their slab.
layout(constant_id = SHAFTS_SPEC_SLICE_DEPTH) const uint kSliceDepth = SHAFTS_SLICE_DEPTH_NEAR_FACE;

void main() {
  int tri = gl_VertexIndex / 3, corner = gl_VertexIndex % 3;
  int v = corner == 0 ? 0 : tri + corner;
  vec2 ndc = pc.polygon[v];
  if (kSliceDepth == SHAFTS_SLICE_DEPTH_INDEX) {
    gl_Position = vec4(ndc, (float(pc.slice_index) + 0.5) / SHAFTS_CULL_DEPTH_SCALE, 1.0);
    return;
  }
  vec3 dir = perspective_direction(frame, ndc);
  float front = pc.plane_distance - 0.5 * pc.thickness;
  float c = dot(frame.shaft_normal, dir);
  // The front face behind the camera: every ray's slab starts at the camera,
  // depth 1 (the near plane) for the whole slice. The 1e-4 margin keeps
  // rounding on the side of drawing.
  float depth = 1.0;
  if (front > 0.0 && c > 0.0) {
    vec4 clip = frame.view_proj * vec4(dir * (front / c) * (1.0 - 1e-4), 1.0);
    depth = clamp(clip.z / clip.w, 0.0, 1.0);
  }
  gl_Position = vec4(ndc, depth, 1.0);
}
