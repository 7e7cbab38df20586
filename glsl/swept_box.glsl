// Where a ray can be in a shadow cast by a box (shared by the reference ray
// march, raymarch.comp, and the epipolar method's march,
// epipolar_march.glsl): outside the box swept away from the sun, V = 1.
#ifndef SHAFTS_SWEPT_BOX_GLSL
#define SHAFTS_SWEPT_BOX_GLSL

// The t in [0, t_max] for which o + t d lies in the box [lo, hi] swept along
// -s (some s' >= 0 puts o + t d + s' s in the box): a convex polygon in the
// (t, s') plane, clipped from a rectangle by the six slab half-planes (the
// CPU's swept_box_interval, engine/reference/shaft_reference.cpp, does the same).
bool swept_box_interval(vec3 lo, vec3 hi, vec3 s, vec3 o, vec3 d, float t_max, out vec2 iv) {
  vec3 centre = 0.5 * (lo + hi);
  float reach = length(o - centre) + t_max * length(d) + length(hi - lo);
  float s_max = (2.0 * reach + 1.0) / length(s);
  vec2 poly[12], next[12];
  int n = 4;
  poly[0] = vec2(0.0, 0.0);
  poly[1] = vec2(t_max, 0.0);
  poly[2] = vec2(t_max, s_max);
  poly[3] = vec2(0.0, s_max);
  for (int k = 0; k < 6 && n > 0; ++k) {
    int axis = k / 2;
    float sign = (k % 2 == 0) ? 1.0 : -1.0;
    // sign (d t + s s') <= sign (bound - o), bound hi for sign +1, lo for -1
    float a = sign * d[axis], b = sign * s[axis];
    float c = sign * ((k % 2 == 0 ? hi[axis] : lo[axis]) - o[axis]);
    int m = 0;
    for (int i = 0; i < n; ++i) {
      vec2 p = poly[i], q = poly[(i + 1) % n];
      float fp = a * p.x + b * p.y - c, fq = a * q.x + b * q.y - c;
      if (fp <= 0.0 && m < 12) next[m++] = p;
      if (((fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0)) && m < 12)
        next[m++] = p + (fp / (fp - fq)) * (q - p);
    }
    n = m;
    for (int i = 0; i < n; ++i) poly[i] = next[i];
  }
  if (n == 0) return false;
  iv = vec2(t_max, 0.0);
  for (int i = 0; i < n; ++i) iv = vec2(min(iv.x, poly[i].x), max(iv.y, poly[i].x));
  iv = clamp(iv, 0.0, t_max);
  return iv.y > iv.x;
}

#endif
