// The view ray of a pixel, for both projections (README, Conventions).
#ifndef SHAFTS_VIEW_GLSL
#define SHAFTS_VIEW_GLSL

// The perspective projection's ray, for the passes that only ever run in a
// perspective view (the shaft slices: FrameSpec::has_shafts), which then do
// not pay for the fisheye side of view_direction's branch on a uniform
// (lavapipe evaluates both sides per fragment).
vec3 perspective_direction(FrameUniforms f, vec2 ndc) {
  vec4 p = f.inv_view_proj * vec4(ndc, 0.5, 1.0);
  return normalize(p.xyz / p.w);
}

// ndc in [-1, 1]^2 with y down (Vulkan). Returns false outside the fisheye disk.
bool view_direction(FrameUniforms f, vec2 ndc, out vec3 dir) {
  if (f.projection == SHAFTS_PROJECTION_FISHEYE) {
    // Equidistant fisheye of the upward hemisphere: (u, v) with v up,
    // r = |(u, v)|, zenith angle theta = r pi/2, direction
    // (sin theta u/r, cos theta, -sin theta v/r).
    vec2 uv = vec2(ndc.x, -ndc.y);
    float r = length(uv);
    if (r > 1.0) {
      dir = vec3(0.0, 1.0, 0.0);
      return false;
    }
    float theta = r * 1.5707963267948966;
    vec2 h = r > 0.0 ? uv / r : vec2(0.0);
    dir = vec3(sin(theta) * h.x, cos(theta), -sin(theta) * h.y);
    return true;
  }
  dir = perspective_direction(f, ndc);
  return true;
}

#endif
