#include "engine/reference/shaft_reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "engine/core/numerics.h"

namespace shafts {
namespace {

// A convex polygon in the (t, s) plane, clipped against half-planes
// a t + b s <= c (Sutherland-Hodgman). Fixed capacity: a rectangle clipped
// by six half-planes has at most ten vertices.
struct Polygon2 {
  static constexpr int kCapacity = 16;
  std::array<glm::dvec2, kCapacity> v{};
  int n = 0;
};

Polygon2 clip(const Polygon2& in, double a, double b, double c) {
  Polygon2 out;
  for (int i = 0; i < in.n; ++i) {
    const glm::dvec2 p = in.v[i], q = in.v[(i + 1) % in.n];
    const double fp = a * p.x + b * p.y - c, fq = a * q.x + b * q.y - c;
    if (fp <= 0 && out.n < Polygon2::kCapacity) out.v[out.n++] = p;
    if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
      const double u = fp / (fp - fq);
      if (out.n < Polygon2::kCapacity) out.v[out.n++] = p + u * (q - p);
    }
  }
  return out;
}

}  // namespace

std::optional<Interval> swept_box_interval(const Aabb& box, const glm::dvec3& sun,
                                           const glm::dvec3& origin, const glm::dvec3& dir,
                                           double t_min, double t_max) {
  if (!(t_max >= t_min) || !std::isfinite(t_max))
    throw std::invalid_argument("swept_box_interval: t_max must be finite and >= t_min");
  // s never needs to exceed the distance from any point of the segment to
  // the farthest point of the box.
  const glm::dvec3 centre = 0.5 * (box.lo + box.hi);
  const double reach = glm::length(origin - centre) +
                       std::max(std::abs(t_min), std::abs(t_max)) * glm::length(dir) +
                       glm::length(box.hi - box.lo);
  const double s_max = (2.0 * reach + 1.0) / glm::length(sun);
  Polygon2 poly;
  poly.n = 4;
  poly.v[0] = {t_min, 0.0};
  poly.v[1] = {t_max, 0.0};
  poly.v[2] = {t_max, s_max};
  poly.v[3] = {t_min, s_max};
  for (int i = 0; i < 3 && poly.n > 0; ++i) {
    // lo_i <= o_i + t d_i + s sun_i <= hi_i
    poly = clip(poly, dir[i], sun[i], box.hi[i] - origin[i]);
    if (poly.n == 0) break;
    poly = clip(poly, -dir[i], -sun[i], origin[i] - box.lo[i]);
  }
  if (poly.n == 0) return std::nullopt;
  Interval iv{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (int i = 0; i < poly.n; ++i) {
    iv.a = std::min(iv.a, poly.v[i].x);
    iv.b = std::max(iv.b, poly.v[i].x);
  }
  iv.a = std::clamp(iv.a, t_min, t_max);
  iv.b = std::clamp(iv.b, t_min, t_max);
  return iv;
}

std::optional<double> ray_box_entry(const Aabb& box, const glm::dvec3& origin,
                                    const glm::dvec3& dir) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (dir[i] == 0.0) {
      if (origin[i] < box.lo[i] || origin[i] > box.hi[i]) return std::nullopt;
      continue;
    }
    double a = (box.lo[i] - origin[i]) / dir[i], b = (box.hi[i] - origin[i]) / dir[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return std::nullopt;
  return t0;
}

ConstantMedium constant_medium(const AtmosphereParams& p) {
  ConstantMedium m;
  m.rayleigh_scattering = p.rayleigh_scattering;
  m.mie_scattering = p.mie_scattering;
  m.extinction = p.rayleigh_scattering + glm::dvec3(p.mie_extinction);
  m.mie_g = p.mie_g;
  m.top = p.top_radius - p.ground_radius;
  m.irradiance = p.sun_irradiance;
  return m;
}

glm::dvec3 constant_medium_inscatter(const ConstantMedium& m, const glm::dvec3& origin,
                                     const glm::dvec3& dir, const glm::dvec3& sun, double a,
                                     double b) {
  if (!(b > a)) return glm::dvec3(0.0);
  if (!(sun.y > 0.0)) return glm::dvec3(0.0);  // the sun below a flat horizon lights nothing
  const double nu = glm::dot(dir, sun);
  const glm::dvec3 phase_sigma = m.rayleigh_scattering * rayleigh_phase(nu) +
                                 glm::dvec3(m.mie_scattering * cornette_shanks_phase(nu, m.mie_g));
  glm::dvec3 out;
  for (int c = 0; c < 3; ++c) {
    const double beta = m.extinction[c];
    // T_view T_sun = exp(-beta (top - y0) / sun.y) exp(-k t), k = beta (1 - dir.y / sun.y):
    // the integral over [a, b] is e^{-k a} (b - a) (1 - e^{-k (b - a)}) / (k (b - a)).
    const double k = beta * (1.0 - dir.y / sun.y);
    const double base = -beta * (m.top - origin.y) / sun.y;
    out[c] = std::exp(base - k * a) * (b - a) * one_minus_exp_neg_over_x(k * (b - a));
  }
  return m.irradiance * phase_sigma * out;
}

namespace {

// Appends the four corners of a face (counter-clockwise seen from outside,
// so cross(p1 - p0, p2 - p0) is the outward normal) as two triangles.
void add_quad(TriangleMesh& m, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c, glm::dvec3 d) {
  const glm::vec3 n(glm::normalize(glm::cross(b - a, c - a)));
  const uint32_t base = uint32_t(m.positions.size());
  for (const glm::dvec3& p : {a, b, c, d}) {
    m.positions.push_back(glm::vec3(p));
    m.normals.push_back(n);
  }
  m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

}  // namespace

Scene make_wall_scene(const WallSceneParams& w) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  Scene s;
  s.path = "(analytic wall scene)";
  s.name = "wall";
  const double pitch = w.camera_pitch_deg * kDeg;
  const glm::dvec3 forward(0.0, std::sin(pitch), -std::cos(pitch));
  Camera cam = camera_looking_at(w.camera, w.camera + forward, w.yfov_deg * kDeg);
  cam.znear = 1.0;
  s.camera = cam;
  s.sun.direction = sun_direction(w.sun_altitude_deg * kDeg, w.sun_azimuth_deg * kDeg);
  s.atmosphere.ground_radius = w.planet_radius;
  s.atmosphere.top_radius = w.planet_radius + w.medium_top;
  s.atmosphere.rayleigh_scale_height = w.scale_height;
  s.atmosphere.mie_scale_height = w.scale_height;

  Terrain t;
  TriangleMesh& m = t.mesh;
  const double x0 = -w.ground_half_x, x1 = w.ground_half_x;
  // Ground, facing +Y.
  add_quad(m, {x0, 0, w.ground_min_z}, {x0, 0, w.ground_max_z}, {x1, 0, w.ground_max_z},
           {x1, 0, w.ground_min_z});
  // The wall: six outward faces.
  const glm::dvec3 lo = w.wall.lo, hi = w.wall.hi;
  add_quad(m, {lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {hi.x, hi.y, hi.z},
           {hi.x, hi.y, lo.z});  // +y
  add_quad(m, {lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z},
           {lo.x, lo.y, hi.z});  // -y
  add_quad(m, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z},
           {lo.x, hi.y, hi.z});  // +z
  add_quad(m, {lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z},
           {hi.x, lo.y, lo.z});  // -z
  add_quad(m, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z},
           {hi.x, lo.y, hi.z});  // +x
  add_quad(m, {lo.x, lo.y, lo.z}, {lo.x, lo.y, hi.z}, {lo.x, hi.y, hi.z},
           {lo.x, hi.y, lo.z});  // -x
  m.bounds = bounds_of(m.positions);
  s.terrain = std::move(t);
  return s;
}

std::optional<double> wall_scene_hit(const WallSceneParams& w, const glm::dvec3& origin,
                                     const glm::dvec3& dir) {
  std::optional<double> t;
  if (dir.y < 0.0) {
    const double tg = -origin.y / dir.y;
    const glm::dvec3 p = origin + tg * dir;
    if (p.x >= -w.ground_half_x && p.x <= w.ground_half_x && p.z >= w.ground_min_z &&
        p.z <= w.ground_max_z)
      t = tg;
  }
  if (auto tw = ray_box_entry(w.wall, origin, dir)) t = t ? std::min(*t, *tw) : *tw;
  return t;
}

glm::dvec3 wall_missing_inscatter(const WallSceneParams& w, const AtmosphereParams& atmosphere,
                                  const glm::dvec3& origin, const glm::dvec3& dir,
                                  const glm::dvec3& sun) {
  const ConstantMedium m = constant_medium(atmosphere);
  auto t_end = wall_scene_hit(w, origin, dir);
  // A ray that never ends leaves the medium at its top (or runs far along it).
  double end = t_end ? *t_end : (dir.y > 0 ? (m.top - origin.y) / dir.y : 1e6);
  auto iv = swept_box_interval(w.wall, sun, origin, dir, 0.0, end);
  if (!iv) return glm::dvec3(0.0);
  return constant_medium_inscatter(m, origin, dir, sun, iv->a, iv->b);
}

}  // namespace shafts
