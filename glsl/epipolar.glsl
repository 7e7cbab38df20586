// The epipolar method's lines (passes/epipolar.h; Engelhardt & Dachsbacher
// 2010): every line runs from the epipole, the sun's point on the screen, to
// a point of the screen's border; shared by every epipolar_* shader. The
// sizes come in EpipolarPush (shared_types.h); the including shader declares
// `frame` and the push block `pc`.
//
// Screen space is pixels, the rectangle of the border pixels' centres,
// [0.5, w - 0.5] x [0.5, h - 0.5]. Line l ends at the border point a fraction
// (l + 0.5) / lines around the rectangle's perimeter (clockwise from its
// top-left corner), so the lines are spread evenly over the border's pixels.
// The epipole is the sun's projection; with the sun behind the camera the
// same division puts it on the anti-sun point, where the shafts converge (the
// view ray toward -sun projects there). Off screen, a line starts where it
// enters the screen; a line whose border point is where it ENTERS (the far
// side of the screen seen from an off-screen epipole) is invalid: no pixel's
// ray from the epipole leaves the screen there. Sample i of a line lies a
// fraction i / (samples - 1) of the way from its start to its border point.
#ifndef SHAFTS_EPIPOLAR_GLSL
#define SHAFTS_EPIPOLAR_GLSL

vec2 epipolar_lo() { return vec2(0.5); }
vec2 epipolar_hi() { return frame.output_size - 0.5; }

// The epipole in pixels. With the sun square to the view direction (w = 0)
// it is at infinity: kept at a large finite distance, where the lines are
// parallel to well within a pixel.
vec2 epipolar_epipole() {
  vec4 c = frame.view_proj * vec4(frame.sun_dir, 0.0);
  float len = max(length(c.xy), 1e-30);
  float w = c.w;
  if (abs(w) < 1e-5 * len) w = (w < 0.0 ? -1e-5 : 1e-5) * len;
  vec2 ndc = c.xy / w;
  // Past 1e5 screens away the lines' directions differ by < 1e-5 rad.
  float r = length(ndc);
  if (r > 1e5) ndc *= 1e5 / r;
  return (ndc * 0.5 + 0.5) * frame.output_size;
}

// At least 1e-6: a 1 x 1 output's rectangle is one point (every line then
// starts and ends on it).
float epipolar_perimeter() {
  vec2 e = epipolar_hi() - epipolar_lo();
  return max(2.0 * (e.x + e.y), 1e-6);
}

// The border point at arc length a (in [0, perimeter)) clockwise from the
// top-left corner (y down: top, right, bottom, left).
vec2 epipolar_border_point(float a) {
  vec2 lo = epipolar_lo(), hi = epipolar_hi(), e = hi - lo;
  if (a < e.x) return vec2(lo.x + a, lo.y);
  a -= e.x;
  if (a < e.y) return vec2(hi.x, lo.y + a);
  a -= e.y;
  if (a < e.x) return vec2(hi.x - a, hi.y);
  a -= e.x;
  return vec2(lo.x, hi.y - min(a, e.y));
}

// Its inverse, for a point on the border.
float epipolar_border_arc(vec2 p) {
  vec2 lo = epipolar_lo(), hi = epipolar_hi(), e = hi - lo;
  // The nearest edge decides (the point lies on one, up to rounding).
  float d_top = abs(p.y - lo.y), d_right = abs(p.x - hi.x), d_bottom = abs(p.y - hi.y),
        d_left = abs(p.x - lo.x);
  float m = min(min(d_top, d_right), min(d_bottom, d_left));
  if (m == d_top) return clamp(p.x - lo.x, 0.0, e.x);
  if (m == d_right) return e.x + clamp(p.y - lo.y, 0.0, e.y);
  if (m == d_bottom) return e.x + e.y + clamp(hi.x - p.x, 0.0, e.x);
  return 2.0 * e.x + e.y + clamp(hi.y - p.y, 0.0, e.y);
}

// The parameters s of the ray o + s d inside the screen rectangle.
vec2 epipolar_clip(vec2 o, vec2 d) {
  vec2 lo = epipolar_lo(), hi = epipolar_hi();
  float s0 = -1e30, s1 = 1e30;
  for (int k = 0; k < 2; ++k) {
    if (abs(d[k]) < 1e-12) {
      if (o[k] < lo[k] || o[k] > hi[k]) return vec2(1e30, -1e30);
      continue;
    }
    float a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    s0 = max(s0, min(a, b));
    s1 = min(s1, max(a, b));
  }
  return vec2(s0, s1);
}

// Line l: its first and last sample's points; false when it is invalid.
bool epipolar_line(uint l, out vec2 start, out vec2 end) {
  vec2 e = epipolar_epipole();
  end = epipolar_border_point((float(l) + 0.5) / float(pc.lines) * epipolar_perimeter());
  vec2 d = end - e;
  start = end;
  if (dot(d, d) < 1e-6) return false;
  vec2 s = epipolar_clip(e, d);
  // The border point must be where the ray from the epipole leaves the
  // screen (s = 1), not where it enters (then it leaves at s > 1). Where it
  // is both (a line grazing a corner, or a screen one pixel wide or high)
  // the line is that one point.
  if (!(s.y >= s.x) || s.y > 1.0 + 1e-4) return false;
  start = e + max(s.x, 0.0) * d;
  return true;
}

// Where a pixel position p lies between the lines: the line index (fractional:
// between floor and floor + 1, modulo lines) whose border points bracket the
// point where the ray from the epipole through p leaves the screen.
float epipolar_line_coord(vec2 p) {
  vec2 e = epipolar_epipole();
  vec2 d = p - e;
  if (dot(d, d) < 1e-6) return 0.0;  // the epipole itself: on every line's first sample
  vec2 s = epipolar_clip(e, d);
  float a = epipolar_border_arc(e + s.y * d);
  return a / epipolar_perimeter() * float(pc.lines) - 0.5;
}

#endif
