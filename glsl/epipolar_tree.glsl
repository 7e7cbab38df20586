// The epipolar method's 1D min/max trees in rectified shadow-map space
// (passes/epipolar.h; Chen, Baran, Durand & Jarosz 2011, "Real-time
// volumetric shadows using 1D min-max mipmaps"; Yusov 2013, GPU Pro 5): the
// sun is directional and the shadow map orthographic, so every view ray of
// one epipolar line (its plane holds the camera and the sun direction)
// projects onto one half-line of the shadow map, from the camera's own
// point `origin` along `axis`, and along it the ray's light-space depth is
// linear in the distance r. Row l of the tree image samples that half-line
// in entries of pc.tree_spacing texels: entry k holds the (min, max) depth
// of every shadow-map texel the 2x2 compare filter (shaft_visibility) reads
// for a point with r in [k, k + 1] pc.tree_spacing, so a ray depth at or
// under the min is lit for certain and one over the max shadowed for
// certain. Level j of the tree holds the (min, max) of 2^j entries.
// The including shader declares `frame` and `pc` and includes
// shafts_common.glsl and epipolar.glsl.
#ifndef SHAFTS_EPIPOLAR_TREE_GLSL
#define SHAFTS_EPIPOLAR_TREE_GLSL

// Row y of node n of level j: the levels stacked along y, level 0 (the
// entries) first, each half as long as the one before (2 entries - 1 rows).
int epipolar_tree_y(uint j, uint n) {
  uint e = pc.tree_entries;
  return int(2u * e - ((2u * e) >> j) + n);
}

// Line l's half-line in shadow-map texels (texel i's centre at i + 0.5, as
// the filter's taps lie), from the camera's point along the projection of
// the view ray through the line's border point (every sample of the line
// projects onto it: epipolar.glsl's lines run from the epipole, so each
// view ray is a s + b d_end with b > 0). False for an invalid line, or one
// whose rays run along the sun (no direction across the map).
bool epipolar_row(uint l, vec2 size, out vec2 origin, out vec2 axis) {
  origin = vec2(0.0);
  axis = vec2(1.0, 0.0);
  vec2 start, end;
  if (!epipolar_line(l, start, end)) return false;
  vec3 dir = perspective_direction(frame, shaft_ndc(end, frame));
  vec4 c0 = frame.light_view_proj * vec4(0.0, 0.0, 0.0, 1.0);
  vec4 cd = frame.light_view_proj * vec4(dir, 0.0);  // orthographic: cd.w = 0
  origin = (c0.xy / c0.w * 0.5 + 0.5) * size;
  vec2 d = cd.xy / c0.w * 0.5 * size;
  if (!(length(d) > 1e-6)) return false;
  axis = normalize(d);
  return true;
}

// How far off its row's half-line (texels) a ray may stray before its march
// is not classified by the tree: the entries' footprints reach
// kEpipolarTreeMargin beyond the filter's taps, and the rays of a line stray
// by the rounding of their screen points only (< 1e-3 texel).
const float kEpipolarTreeMargin = 0.05;
const float kEpipolarTreeStray = 0.04;

#endif
