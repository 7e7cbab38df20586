#include "passes/shaft_slicing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

#include "engine/core/numerics.h"
#include "engine/scene/shadow_fit.h"
#include "engine/scene/shaft_methods.h"
#include "passes/cloud_slicing.h"

namespace shafts {
namespace {

HalfSpace half_space(glm::dvec3 a, double w) {
  const double len = glm::length(a);
  return {a / len, w / len};
}

// Every vertex of a bounded convex polytope: the feasible intersections of
// three of its planes (a few hundred 3x3 solves for the polytopes here).
std::vector<glm::dvec3> polytope_vertices(const Polytope& p) {
  std::vector<glm::dvec3> out;
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (size_t k = j + 1; k < n; ++k) {
        const glm::dvec3 a(p[i]), b(p[j]), c(p[k]);
        const double det = glm::dot(a, glm::cross(b, c));
        if (std::abs(det) < 1e-12) continue;
        const glm::dvec3 x =
            (p[i].w * glm::cross(b, c) + p[j].w * glm::cross(c, a) + p[k].w * glm::cross(a, b)) /
            det;
        const double tol = 1e-7 * (1.0 + glm::length(x));
        bool inside = true;
        for (const HalfSpace& h : p)
          if (glm::dot(glm::dvec3(h), x) > h.w + tol) {
            inside = false;
            break;
          }
        if (inside) out.push_back(x);
      }
  return out;
}

Polytope joined(const Polytope& a, const Polytope& b) {
  Polytope r = a;
  r.insert(r.end(), b.begin(), b.end());
  return r;
}

// The camera's frame and frustum (the projection of engine/frame/frame.cpp:
// view_projection).
struct ViewFrame {
  glm::dvec3 forward, up, right;
  double tx = 1, ty = 1, znear = 0.1;
  glm::dvec3 corner(double sx, double sy) const {  // ndc (sx, sy), y down
    return forward + right * (sx * tx) - up * (sy * ty);
  }
  glm::dvec2 ndc(const glm::dvec3& x) const {
    const double z = glm::dot(x, forward);
    return {glm::dot(x, right) / (z * tx), -glm::dot(x, up) / (z * ty)};
  }
};

ViewFrame view_frame(const FrameSpec& s) {
  ViewFrame v;
  v.forward = glm::normalize(s.camera.forward);
  v.up = glm::normalize(s.camera.up - v.forward * glm::dot(s.camera.up, v.forward));
  v.right = glm::cross(v.forward, v.up);
  v.ty = std::tan(s.camera.yfov * 0.5);
  v.tx = v.ty * double(s.width) / double(s.height);
  v.znear = s.camera.znear > 0 ? s.camera.znear : 0.1;
  return v;
}

// The distance along a camera ray to where it leaves the atmosphere or meets
// the ground sphere (terrain ignored: the view volume must be conservative).
double ray_length_in_atmosphere(const FrameSpec& s, const glm::dvec3& dir) {
  const AtmosphereParams& a = s.atmosphere;
  const double R = a.ground_radius;
  const glm::dvec3 up = glm::normalize(s.camera.position - glm::dvec3(0.0, -R, 0.0));
  const double h = std::max(altitude_of(s.camera.position, R), 0.0);
  const double mu = glm::dot(glm::normalize(dir), up);
  const double tg = distance_to_ground(R, h, mu);
  if (tg >= 0.0) return tg;
  return distance_to_top_sphere(R, a.top_radius, h, mu);
}

glm::dvec3 slice_normal(const FrameSpec& s) {
  // The clouds' half-angle rule (passes/clouds.h), pointed away from the camera.
  const glm::dvec3 l = glm::normalize(s.sun_direction);
  const glm::dvec3 v = glm::normalize(s.camera.forward);
  glm::dvec3 n = glm::normalize(glm::dot(l, v) >= 0.0 ? l + v : l - v);
  return glm::dot(n, v) >= 0.0 ? n : -n;
}

// The lowest world y a ray can see inside a shadow prism: the ground sphere
// falls below y = 0 away from the origin, by r^2 / 2R at horizontal distance
// r. r_max is taken where the prism crosses y = 0; twice the drop there is
// kept as margin for the prism's reach below it.
double floor_y(const FrameSpec& s, const Polytope& prism, double lowest_caster) {
  const glm::dvec3 cam = s.camera.position;
  Polytope at_zero = prism;
  at_zero.push_back(half_space({0, 1, 0}, -cam.y));
  at_zero.push_back(half_space({0, -1, 0}, cam.y));
  double r_max = 0.0;
  for (const glm::dvec3& x : polytope_vertices(at_zero))
    r_max = std::max(r_max, glm::length(glm::dvec2(x.x + cam.x, x.z + cam.z)));
  const double R = s.atmosphere.ground_radius;
  const double r = std::min(r_max, R);
  const double drop = r * r / (R + std::sqrt((R - r) * (R + r)));
  return std::min(lowest_caster, 0.0) - 2.0 * drop - 1.0;
}

}  // namespace

std::optional<std::pair<double, double>> polytope_extent(const Polytope& p, const glm::dvec3& n) {
  std::vector<glm::dvec3> v = polytope_vertices(p);
  if (v.empty()) return std::nullopt;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const glm::dvec3& x : v) {
    lo = std::min(lo, glm::dot(x, n));
    hi = std::max(hi, glm::dot(x, n));
  }
  return std::pair{lo, hi};
}

double ShaftSlicing::shielded_farthest() const {
  double far = 0;
  for (const Polytope& b : bounds) {
    Polytope p = b;
    p.insert(p.end(), view.begin(), view.end());
    far = std::max(far, polytope_farthest(p));
  }
  return far;
}

double polytope_farthest(const Polytope& p) {
  double far = 0;
  for (const glm::dvec3& x : polytope_vertices(p)) far = std::max(far, glm::length(x));
  return far;
}

std::pair<double, double> shaft_constant_density(const FrameSpec& spec, const ShaftSlicing& s) {
  const AtmosphereParams& a = spec.atmosphere;
  const double R = a.ground_radius;
  if (spec.shaft_density_altitude)
    return {rayleigh_density(a, *spec.shaft_density_altitude),
            mie_density(a, *spec.shaft_density_altitude)};
  const ViewFrame vf = view_frame(spec);
  const glm::dvec3 cam = spec.camera.position;
  const Heightmap* hm = spec.has_terrain() && spec.scene->terrain->heightmap
                            ? &*spec.scene->terrain->heightmap
                            : nullptr;
  double length = 0, sum_r = 0, sum_m = 0;
  constexpr int kRays = 8, kSamples = 16;
  for (int j = 0; j < kRays; ++j)
    for (int i = 0; i < kRays; ++i) {
      const glm::dvec3 d =
          glm::normalize(vf.corner(-1.0 + 2.0 * (i + 0.5) / kRays, -1.0 + 2.0 * (j + 0.5) / kRays));
      double t_end = ray_length_in_atmosphere(spec, d);
      if (hm)
        if (auto t = hm->intersect({cam, d}, t_end)) t_end = *t;
      for (const Polytope& b : s.bounds) {
        double t0 = 0, t1 = t_end;
        for (const HalfSpace& h : b) {  // a . (t d) <= w
          const double ad = glm::dot(glm::dvec3(h), d);
          if (std::abs(ad) < 1e-15) {
            if (h.w < 0) t1 = -1;
          } else if (ad > 0) {
            t1 = std::min(t1, h.w / ad);
          } else {
            t0 = std::max(t0, h.w / ad);
          }
        }
        if (!(t1 > t0)) continue;
        const double dt = (t1 - t0) / kSamples;
        for (int k = 0; k < kSamples; ++k) {
          const double h = std::max(altitude_of(cam + (t0 + (k + 0.5) * dt) * d, R), 0.0);
          sum_r += rayleigh_density(a, h) * dt;
          sum_m += mie_density(a, h) * dt;
          length += dt;
        }
      }
    }
  if (!(length > 0)) {  // no bound in view: the camera's densities
    const double h = std::max(altitude_of(cam, R), 0.0);
    return {rayleigh_density(a, h), mie_density(a, h)};
  }
  return {sum_r / length, sum_m / length};
}

ShaftSlicing shaft_bound(const FrameSpec& s) {
  ShaftSlicing r;
  if (!(s.has_terrain() || s.has_clouds()) || s.projection != Projection::Perspective) return r;
  r.normal = slice_normal(s);
  const glm::dvec3 n = r.normal;
  const ViewFrame vf = view_frame(s);
  const glm::dvec3 cam = s.camera.position;

  // The view volume: frustum sides through the camera, the near plane, out to
  // the end of the longest ray (sampled over the screen, edges included).
  double far = 0.0, view_max = 0.0;
  constexpr int kGrid = 32;
  for (int j = 0; j <= kGrid; ++j)
    for (int i = 0; i <= kGrid; ++i) {
      glm::dvec3 d = glm::normalize(vf.corner(-1.0 + 2.0 * i / kGrid, -1.0 + 2.0 * j / kGrid));
      double t = ray_length_in_atmosphere(s, d);
      far = std::max(far, t);
      view_max = std::max(view_max, t * glm::dot(n, d));
    }
  view_max = view_max * 1.001 + 1.0;
  const double box = far * 1.01 + 10.0;
  const std::array<glm::dvec3, 4> c = {vf.corner(-1, -1), vf.corner(1, -1), vf.corner(1, 1),
                                       vf.corner(-1, 1)};
  for (int i = 0; i < 4; ++i) {
    glm::dvec3 a = glm::cross(c[i], c[(i + 1) % 4]);
    if (glm::dot(a, vf.forward) > 0) a = -a;
    r.view.push_back(half_space(a, 0.0));
  }
  r.view.push_back(half_space(-vf.forward, -vf.znear));
  for (int k = 0; k < 3; ++k) {
    glm::dvec3 e(0.0);
    e[k] = 1.0;
    r.view.push_back(half_space(e, box));
    r.view.push_back(half_space(-e, box));
  }
  // Along n the view volume starts at the camera, not at the near plane: the
  // terrain and sky passes integrate from the camera (a 1 m gap before the
  // near plane was a measured -0.16% of the full volume's in-scattering).
  r.view_min = 0.0;
  r.view_max = view_max;
  r.view.push_back(half_space(n, r.view_max));

  const bool sun_up = s.sun_direction.y > 0.01;
  if (s.has_terrain()) {
    // The shadow map's volume: light-space x, y in [-1, 1], depth >= 0.
    const glm::dmat4 m = shadow_fit(s);
    auto row = [&](int i) { return glm::dvec4(m[0][i], m[1][i], m[2][i], m[3][i]); };
    Polytope p;
    for (int i = 0; i < 2; ++i) {
      glm::dvec4 rw = row(i);
      p.push_back(half_space(glm::dvec3(rw), 1.0 - rw.w));
      p.push_back(half_space(-glm::dvec3(rw), 1.0 + rw.w));
    }
    glm::dvec4 rz = row(2);
    p.push_back(half_space(-glm::dvec3(rz), rz.w));
    if (sun_up) {
      const Box3& tb = s.scene->terrain->mesh.bounds;  // computed once, with the terrain
      const double y_lo = tb.lo.y, y_hi = tb.hi.y;
      p.push_back(half_space({0, 1, 0}, y_hi - cam.y + 1.0));
      const double y_floor = floor_y(s, joined(p, r.view), y_lo);
      p.push_back(half_space({0, -1, 0}, -(y_floor - cam.y)));
    }
    r.bounds.push_back(p);
  }
  if (s.has_clouds()) {
    // The attenuation buffer's volume: the sun's view of the box (u, v in
    // [0, 1]), beyond its sun-side face, under its top.
    const CloudSlicing cs = cloud_slicing(s);
    const glm::dmat4& m = cs.sun_view;
    auto row = [&](int i) { return glm::dvec4(m[0][i], m[1][i], m[2][i], m[3][i]); };
    Polytope p;
    for (int i = 0; i < 2; ++i) {
      glm::dvec4 rw = row(i);
      p.push_back(half_space(-glm::dvec3(rw), rw.w));       // u >= 0
      p.push_back(half_space(glm::dvec3(rw), 1.0 - rw.w));  // u <= 1
    }
    const glm::dvec3 l = glm::normalize(s.sun_direction);
    double sun_side = -1e300, y_lo = 1e300, y_hi = -1e300;
    for (const glm::dvec3& w : cloud_box_world(*s.scene->clouds)) {
      sun_side = std::max(sun_side, glm::dot(w - cam, l));
      y_lo = std::min(y_lo, w.y);
      y_hi = std::max(y_hi, w.y);
    }
    p.push_back(half_space(l, sun_side + 1.0));
    if (sun_up) {
      p.push_back(half_space({0, 1, 0}, y_hi - cam.y + 1.0));
      const double lowest = s.has_terrain() ? s.scene->terrain->mesh.bounds.lo.y : 0.0;
      const double y_floor = floor_y(s, joined(p, r.view), std::min(lowest, y_lo));
      p.push_back(half_space({0, -1, 0}, -(y_floor - cam.y)));
    }
    r.bounds.push_back(p);
  }
  return r;
}

ShaftSlicing shaft_slicing(const FrameSpec& s) {
  if (!s.has_shafts()) return {};
  ShaftSlicing r = shaft_bound(s);
  const glm::dvec3 n = r.normal;
  const ViewFrame vf = view_frame(s);
  std::tie(r.rho_r, r.rho_m) = shaft_constant_density(s, r);
  const ShaftMethodTraits& method = shaft_method_traits(s.shaft_method);
  if (!method.slices) return r;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  if (method.whole_view_volume) {
    lo = r.view_min;
    hi = r.view_max;
  } else {
    for (const Polytope& b : r.bounds)
      if (auto e = polytope_extent(joined(b, r.view), n)) {
        lo = std::min(lo, e->first);
        hi = std::max(hi, e->second);
      }
  }
  if (lo < 10.0 * vf.znear) lo = r.view_min;  // the bound reaches the camera
  lo = std::max(lo, r.view_min);
  hi = std::min(hi, r.view_max);
  if (!(hi > lo) || s.shaft_slices == 0) return r;  // no shadow reaches the view
  r.bound_min = lo;
  r.bound_max = hi;
  r.count = s.shaft_slices;
  r.spacing = (hi - lo) / double(r.count);
  r.quadratic = method.whole_view_volume;
  r.coverage = (hi - lo) / (r.view_max - r.view_min);
  return r;
}

namespace {

using Polygon = std::vector<glm::dvec2>;

Polygon clip_polygon(const Polygon& in, glm::dvec2 a, double c) {  // keep a . p <= c
  Polygon out;
  for (size_t i = 0; i < in.size(); ++i) {
    const glm::dvec2 p = in[i], q = in[(i + 1) % in.size()];
    const double fp = glm::dot(a, p) - c, fq = glm::dot(a, q) - c;
    if (fp <= 0) out.push_back(p);
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) out.push_back(p + (fp / (fp - fq)) * (q - p));
  }
  return out;
}

double cross2(glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
  return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Andrew's monotone chain, counter-clockwise. A turn is dropped only when it
// is not strictly left (cross <= 0): with a tolerance (it was 1e-15) a true
// corner was dropped where two points differed in x by rounding only, since
// the cross product then scales with that tiny difference (a slice section
// whose left edge had x = -0.99999999999999967 and -0.99999999999999922 lost
// its corner (-1, -1): cumulus, 4 of 83 slabs missing for the pixels toward
// the densest cloud, the subtract methods 12% short of the reference there).
Polygon convex_hull(Polygon pts) {
  std::sort(pts.begin(), pts.end(),
            [](glm::dvec2 a, glm::dvec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  if (pts.size() < 3) return pts;
  Polygon h(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 2], h[k - 1], pts[i - 1]) <= 0.0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

double area(const Polygon& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += cross2({0, 0}, p[i], p[(i + 1) % p.size()]);
  return 0.5 * std::abs(a);
}

}  // namespace

std::vector<SlicePolygon> shaft_slice_polygons(const FrameSpec& spec, const ShaftSlicing& s) {
  std::vector<SlicePolygon> out;
  if (s.count == 0) return out;
  const ViewFrame vf = view_frame(spec);
  const glm::dvec3 n = s.normal;
  const glm::dvec3 u = glm::normalize(
      glm::cross(n, std::abs(n.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0)));
  const glm::dvec3 v = glm::cross(n, u);
  // Fullvolume slices the view volume alone; the others plane ∩ each bound.
  std::vector<Polytope> volumes;
  if (shaft_method_traits(spec.shaft_method).whole_view_volume)
    volumes.push_back(s.view);
  else
    for (const Polytope& b : s.bounds) volumes.push_back(joined(b, s.view));
  double big = 0;  // a square in the plane that holds the view volume's section
  for (const HalfSpace& h : s.view) big = std::max(big, std::abs(h.w));
  big *= 4.0;
  // Planes nearer than this cut the near plane: their section of the view
  // volume (clipped at the near plane for the projection) would miss pixels
  // whose rays meet the plane before the near plane. Such slices (the first
  // of the quadratic spacing, or a bound at the camera) are drawn with the
  // whole screen's polygon, taken at this distance; the fragment shader uses
  // the true D_k, and a larger polygon only costs fragments that find nothing.
  double near_limit = 0;
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0}) {
      const glm::dvec3 c = glm::normalize(vf.corner(sx, sy));
      if (glm::dot(c, n) > 0)
        near_limit = std::max(near_limit, vf.znear * glm::dot(c, n) / glm::dot(c, vf.forward));
    }
  near_limit = near_limit * 1.01 + 1e-3;
  for (uint32_t k = 0; k < s.count; ++k) {
    const double d_k = s.plane(k);
    const bool near = d_k < near_limit;
    const double d = near ? near_limit : d_k;
    Polygon pts;
    for (const Polytope& vol : near ? std::vector<Polytope>{s.view} : volumes) {
      Polygon poly = {{-big, -big}, {big, -big}, {big, big}, {-big, big}};
      for (const HalfSpace& h : vol) {
        // a . (d n + x u + y v) <= w
        const glm::dvec3 a(h);
        poly = clip_polygon(poly, {glm::dot(a, u), glm::dot(a, v)}, h.w - d * glm::dot(a, n));
        if (poly.empty()) break;
      }
      for (const glm::dvec2& q : poly) {
        glm::dvec2 p = vf.ndc(d * n + q.x * u + q.y * v);
        pts.push_back(glm::clamp(p, glm::dvec2(-1.0), glm::dvec2(1.0)));
      }
    }
    Polygon hull = convex_hull(pts);
    if (hull.size() < 3 || area(hull) <= 0) continue;
    if (hull.size() > kMaxSliceVertices) {  // too many for the push constants: its bounding box
      glm::dvec2 lo(1e300), hi(-1e300);
      for (const glm::dvec2& p : hull) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      hull = {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
    }
    out.push_back({d_k, s.thickness(k), hull, k});
  }
  return out;
}

double shaft_fill(const std::vector<SlicePolygon>& polygons, uint32_t count) {
  if (count == 0) return 0.0;
  double sum = 0;
  for (const SlicePolygon& p : polygons) sum += area(p.ndc) / 4.0;
  return sum / count;
}

}  // namespace shafts
