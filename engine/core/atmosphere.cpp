#include "engine/core/atmosphere.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "engine/core/numerics.h"

namespace shafts {

gpu::Atmosphere AtmosphereParams::to_gpu() const {
  gpu::Atmosphere a{};
  a.ground_radius = float(ground_radius);
  a.top_radius = float(top_radius);
  a.rayleigh_scale_height = float(rayleigh_scale_height);
  a.mie_scale_height = float(mie_scale_height);
  a.rayleigh_scattering = glm::vec3(rayleigh_scattering);
  a.mie_scattering = float(mie_scattering);
  a.sun_irradiance = glm::vec3(sun_irradiance);
  a.sun_angular_radius = float(sun_angular_radius);
  a.mie_extinction = float(mie_extinction);
  a.mie_g = float(mie_g);
  return a;
}

double rayleigh_density(const AtmosphereParams& p, double h) {
  return std::exp(-h / p.rayleigh_scale_height);
}

double mie_density(const AtmosphereParams& p, double h) {
  return std::exp(-h / p.mie_scale_height);
}

glm::dvec3 rayleigh_scattering_coefficient(const AtmosphereParams& p, double h) {
  return p.rayleigh_scattering * rayleigh_density(p, h);
}

double mie_scattering_coefficient(const AtmosphereParams& p, double h) {
  return p.mie_scattering * mie_density(p, h);
}

glm::dvec3 extinction_coefficient(const AtmosphereParams& p, double h) {
  return p.rayleigh_scattering * rayleigh_density(p, h) + p.mie_extinction * mie_density(p, h);
}

double vertical_transmittance_closed_form(const AtmosphereParams& p, int channel) {
  // Integral of beta e^{-h/H} dh over [0, h_top] is beta H (1 - e^{-h_top/H}).
  const double h_top = p.top_radius - p.ground_radius;
  const double depth =
      p.rayleigh_scattering[channel] * p.rayleigh_scale_height *
          -std::expm1(-h_top / p.rayleigh_scale_height) +
      p.mie_extinction * p.mie_scale_height * -std::expm1(-h_top / p.mie_scale_height);
  return std::exp(-depth);
}

namespace {

constexpr int kOrder = 8;  // Gauss-Legendre points per segment

// A ray parameterised by x, its signed distance past the perigee (the point
// of the line closest to the planet centre): altitude is then an even,
// monotonic-in-|x| function h(x) = sqrt(r_p^2 + x^2) - R, so segments can be
// placed by altitude on each side of the perigee, and the formulas below have
// no cancellation whatever the direction.
struct RayGeometry {
  double R = 0.0;        // ground radius
  double r_p = 0.0;      // perigee radius (0 for a vertical ray)
  double h_p = 0.0;      // perigee altitude r_p - R (signed; -R for a vertical ray)
  double x_start = 0.0;  // x of the ray origin (= r mu)
};

RayGeometry make_ray(double R, double h, double mu) {
  mu = std::clamp(mu, -1.0, 1.0);
  const double r = R + h;
  RayGeometry g;
  g.R = R;
  g.r_p = r * std::sqrt((1.0 - mu) * (1.0 + mu));
  // r_p - R = (r^2 (1 - mu^2) - R^2) / (r_p + R) = (h (2R + h) - (r mu)^2) / (r_p + R).
  g.h_p = (h * (2.0 * R + h) - (r * mu) * (r * mu)) / (g.r_p + R);
  g.x_start = r * mu;
  return g;
}

// |x| at which the ray is at altitude `altitude` (>= h_p):
// sqrt(rho^2 - r_p^2) = sqrt((altitude - h_p)(2R + altitude + h_p)).
double perigee_distance_at_altitude(const RayGeometry& g, double altitude) {
  return std::sqrt(std::max(0.0, (altitude - g.h_p) * (2.0 * g.R + altitude + g.h_p)));
}

// h(x) = h_p + (sqrt(r_p^2 + x^2) - r_p) = h_p + x^2 / (sqrt(r_p^2 + x^2) + r_p).
double altitude_at(const RayGeometry& g, double x) {
  const double denom = std::sqrt(g.r_p * g.r_p + x * x) + g.r_p;
  return denom > 0.0 ? g.h_p + x * x / denom : g.h_p;
}

// The part of the ray inside the atmosphere, as an x interval [a, b].
struct RayInterval {
  double a = 0.0, b = 0.0;
  bool hits_ground = false;
  bool empty() const { return !(a < b); }
};

RayInterval atmosphere_interval(const AtmosphereParams& p, const RayGeometry& g,
                                double max_distance) {
  RayInterval iv;
  const double h_top = p.top_radius - p.ground_radius;
  if (g.h_p >= h_top) {  // the line passes above the atmosphere
    iv.a = iv.b = 0.0;
    return iv;
  }
  const double x_top = perigee_distance_at_altitude(g, h_top);
  iv.a = std::max(g.x_start, -x_top);
  iv.b = x_top;
  // From a start at or above the ground, a ray heading down (x < 0) toward a
  // perigee below the ground crosses the ground first, at x = -x_ground.
  if (g.h_p < 0.0 && g.x_start < 0.0) {
    iv.b = std::min(iv.b, -perigee_distance_at_altitude(g, 0.0));
    iv.hits_ground = true;
  }
  if (max_distance < kInfiniteDistance) {
    const double x_max = g.x_start + max_distance;
    if (x_max < iv.b) {
      iv.b = x_max;
      iv.hits_ground = false;  // stopped before the ground
    }
  }
  return iv;
}

// Sorted segment boundaries along x. Fixed capacity: no allocation per ray
// (sky_radiance builds one of these for every sun ray it traces).
struct Breakpoints {
  static constexpr int kCapacity = 192;
  std::array<double, kCapacity> x{};
  int count = 0;
  void push(double v) {
    if (count < kCapacity) x[count++] = v;
  }
};

// Boundaries on one side of the perigee between |x| = lo and |x| = hi
// (0 <= lo <= hi), placed by altitude above the low end: the first steps are
// half the smaller scale height, then they grow by 30% so that the thin upper
// atmosphere costs few segments. Density changes by at most e^{-1/2} over a
// low segment, which the 8-point rule integrates to ~1e-15.
int branch_breakpoints(const AtmosphereParams& p, const RayGeometry& g, double lo, double hi,
                       std::array<double, Breakpoints::kCapacity>& out) {
  const double step0 = 0.5 * std::min(p.rayleigh_scale_height, p.mie_scale_height);
  const double h_lo = altitude_at(g, lo);
  int n = 0;
  out[n++] = lo;
  double delta = step0;
  while (n < Breakpoints::kCapacity / 2 - 1) {
    const double x = perigee_distance_at_altitude(g, h_lo + delta);
    if (!(x < hi)) break;
    if (x > out[n - 1]) out[n++] = x;
    delta += std::max(step0, 0.3 * delta);
  }
  out[n++] = hi;
  return n;
}

Breakpoints altitude_breakpoints(const AtmosphereParams& p, const RayGeometry& g,
                                 const RayInterval& iv) {
  Breakpoints bp;
  std::array<double, Breakpoints::kCapacity> branch{};
  if (iv.a < 0.0) {  // the part before the perigee, traversed toward decreasing |x|
    const double lo = iv.b < 0.0 ? -iv.b : 0.0;
    const int n = branch_breakpoints(p, g, lo, -iv.a, branch);
    for (int i = n - 1; i >= 0; --i) bp.push(-branch[i]);
  }
  if (iv.b > 0.0) {
    const double lo = iv.a > 0.0 ? iv.a : 0.0;
    const int n = branch_breakpoints(p, g, lo, iv.b, branch);
    for (int i = (bp.count > 0 ? 1 : 0); i < n; ++i) bp.push(branch[i]);  // 0 already pushed
  }
  return bp;
}

// Optical depth over [u, v] along g (8-point rule; extinction is smooth).
glm::dvec3 segment_optical_depth(const AtmosphereParams& p, const RayGeometry& g, double u,
                                 double v) {
  return integrate_gauss_legendre<kOrder>(
      [&](double x) { return extinction_coefficient(p, altitude_at(g, x)); }, u, v);
}

glm::dvec3 interval_optical_depth(const AtmosphereParams& p, const RayGeometry& g,
                                  const RayInterval& iv, ReferenceQuadrature q) {
  if (iv.empty()) return glm::dvec3(0.0);
  const Breakpoints bp = altitude_breakpoints(p, g, iv);
  const int pieces = std::max(1, q.refinement);
  glm::dvec3 depth(0.0);
  for (int i = 0; i + 1 < bp.count; ++i) {
    const double len = (bp.x[i + 1] - bp.x[i]) / pieces;
    for (int k = 0; k < pieces; ++k)
      depth += segment_optical_depth(p, g, bp.x[i] + k * len,
                                     k + 1 == pieces ? bp.x[i + 1] : bp.x[i] + (k + 1) * len);
  }
  return depth;
}

}  // namespace

glm::dvec3 optical_depth_along_ray(const AtmosphereParams& p, double h, double mu,
                                   double max_distance, ReferenceQuadrature q) {
  h = std::max(h, 0.0);
  const RayGeometry g = make_ray(p.ground_radius, h, mu);
  return interval_optical_depth(p, g, atmosphere_interval(p, g, max_distance), q);
}

glm::dvec3 transmittance(const AtmosphereParams& p, double h, double mu, ReferenceQuadrature q) {
  h = std::max(h, 0.0);
  const RayGeometry g = make_ray(p.ground_radius, h, mu);
  const RayInterval iv = atmosphere_interval(p, g, kInfiniteDistance);
  if (iv.hits_ground) return glm::dvec3(0.0);
  return glm::exp(-interval_optical_depth(p, g, iv, q));
}

// Modelling decision: the sun is a disk of angular radius
// p.sun_angular_radius, not a point. A point sun would make g_sun jump from
// its grazing value (a few per cent) to 0 the instant its centre crosses the
// local horizon, i.e. a hard edge on the Earth's shadow and a visible step in
// the sky at sunset; with the disk, sunlight fades over the ~2 minutes the
// disk takes to set. The visible fraction f of the disk above the (straight)
// horizon line multiplies the transmittance along the sun ray at
// max(sun elevation, horizon elevation): while the centre is above the
// horizon the light of the whole disk is approximated by the ray to its
// centre, and once below, by the grazing ray, which is the last line of sight
// the remaining sliver of the disk shines along. The product is continuous in
// the sun elevation and free of NaN (the grazing ray never counts as hitting
// the ground). Limb darkening and refraction are not modelled.
glm::dvec3 sun_transmittance(const AtmosphereParams& p, double h, double mu_s,
                             ReferenceQuadrature q) {
  h = std::max(h, 0.0);
  const double R = p.ground_radius;
  const double dip = horizon_dip(R, h);
  const double elevation = std::asin(std::clamp(mu_s, -1.0, 1.0));
  const double fraction = visible_disk_fraction(elevation + dip, p.sun_angular_radius);
  if (fraction <= 0.0) return glm::dvec3(0.0);
  RayGeometry g;
  if (elevation > -dip) {
    g = make_ray(R, h, mu_s);
    // Heading down but above the horizon, the perigee ahead is above the
    // ground; rounding must not turn a near-grazing ray into a ground hit.
    // (Heading up, the perigee is behind the point and may be anywhere.)
    if (g.x_start < 0.0 && g.h_p < 0.0) {
      g.h_p = 0.0;
      g.r_p = R;
    }
  } else {  // the grazing ray, tangent to the ground
    g.R = R;
    g.r_p = R;
    g.h_p = 0.0;
    g.x_start = -std::sqrt(h * (2.0 * R + h));
  }
  RayInterval iv = atmosphere_interval(p, g, kInfiniteDistance);
  iv.hits_ground = false;
  return fraction * glm::exp(-interval_optical_depth(p, g, iv, q));
}

namespace {

// A segment [x0, x1] of the view ray parameterised by y in [0, 1]. Next to
// the ground (camera on it, or the ray ending on it) the horizon dip and the
// grazing sun ray's length go as sqrt(h), i.e. as sqrt(distance) for a ray
// that is not tangent, so there x is quadratic in y (x = x0 + L y^2, or
// x = x1 - L (1 - y)^2) and the integrand is analytic in y.
struct Span {
  double x0 = 0.0, x1 = 0.0;
  int sqrt_end = 0;  // 0 none, -1 at x0, +1 at x1
  double x(double y) const {
    const double L = x1 - x0;
    if (sqrt_end < 0) return x0 + L * y * y;
    if (sqrt_end > 0) return x1 - L * (1.0 - y) * (1.0 - y);
    return x0 + L * y;
  }
  double dx_dy(double y) const {
    const double L = x1 - x0;
    if (sqrt_end < 0) return 2.0 * L * y;
    if (sqrt_end > 0) return 2.0 * L * (1.0 - y);
    return L;
  }
};

// Sorted points in [0, 1] of one span, fixed capacity.
struct SpanPoints {
  static constexpr int kCapacity = 64;
  std::array<double, kCapacity> y{};
  int count = 0;
  void push(double v) {
    if (count < kCapacity) y[count++] = v;
  }
  bool contains(double v) const {
    for (int i = 0; i < count; ++i)
      if (y[i] == v) return true;
    return false;
  }
};

// The sun as seen from the points x of one view ray.
struct SunAlongRay {
  const RayGeometry& g;
  double R, r;      // ground radius; the camera's distance from the centre
  double mu_s, nu;  // sun zenith cosine at the camera; cosine of view and sun
  double radius;    // angular radius of the disk
  bool point_sun;   // no disk (radius 0): D is then the elevation itself
  // Sun zenith cosine at the sample x: the local zenith there is
  // (camera - centre + t view) / r(x), t = x - x_start.
  double zenith_cosine(double x) const {
    return zenith_cosine_along_ray(r, R + altitude_at(g, x), mu_s, nu, x - g.x_start);
  }
  // D, the sun's elevation above the local horizon in sun radii.
  double disk_position(double x) const {
    const double e = std::asin(zenith_cosine(x)) + horizon_dip(R, altitude_at(g, x));
    return point_sun ? e : e / radius;
  }
};

// Near the ground the sqrt(h) terms (horizon dip, grazing sun ray) have
// branch points where the ray's line meets the ground sphere,
// h(x) = h_p + x^2 / (2R) ~ 0: at x = +-x_g = +-sqrt(-h_p (2R + h_p)) when
// the perigee is below the ground (the ray hits the ground, or the camera
// is low and looks up), at x = +-i sqrt(2 R h_p) when it is above (a ray
// skimming the ground, e.g. at the horizon from 1.7 m). The pieces are
// graded geometrically away from these points so that each is no longer
// than about its distance from them; the ends that touch the ground get
// the sqrt map instead (see Span). Adds the points to `bp`, sorted.
void grade_toward_ground_branch_points(const AtmosphereParams& p, const RayGeometry& g,
                                       const RayInterval& iv, Breakpoints& bp) {
  const double R = p.ground_radius;
  const double h_scale = std::max(p.rayleigh_scale_height, p.mie_scale_height);
  const double length = iv.b - iv.a;
  const int altitude_count = bp.count;
  // Points origin + direction * delta0 * 2^k inside the interval and not
  // right next to its ends (the span touching the ground must keep the map).
  const auto grade_from = [&](double origin, double direction, double delta0) {
    for (double delta = delta0; delta < 4.0 * length && bp.count < Breakpoints::kCapacity;
         delta *= 2.0) {
      const double x = origin + direction * delta;
      if (x > iv.a + 0.25 * delta && x < iv.b - 0.25 * delta) bp.push(x);
    }
  };
  if (std::abs(g.h_p) < h_scale) {
    if (g.h_p >= 0.0) {
      const double d = std::sqrt(2.0 * R * g.h_p);
      if (d > 0.0) {
        grade_from(0.0, 1.0, 0.5 * d);
        grade_from(0.0, -1.0, 0.5 * d);
      }
    } else {
      const double x_g = perigee_distance_at_altitude(g, 0.0);
      for (double branch : {-x_g, x_g}) {
        const double tolerance = 1e-12 * (std::abs(branch) + length);
        if (branch <= iv.a) {
          const double dist = iv.a - branch;
          if (dist > tolerance) grade_from(branch, 1.0, 2.0 * std::max(dist, 1e-3));
        } else if (branch >= iv.b) {
          const double dist = branch - iv.b;
          if (dist > tolerance) grade_from(branch, -1.0, 2.0 * std::max(dist, 1e-3));
        }
      }
    }
  }
  if (bp.count > altitude_count) std::sort(bp.x.begin(), bp.x.begin() + bp.count);
}

// The sun-disk crossings (D = -1, 0, +1; D = 0 alone for a point sun) in one
// span, found by probing and bisection in y: added to `points`, and those of
// the disk's edges (D = +-1) to `edges` as well.
void find_disk_crossings(const SunAlongRay& sun, const Span& span, SpanPoints& points,
                         SpanPoints& edges) {
  constexpr int kProbes = 4;
  const std::array<double, 3> levels{-1.0, 0.0, 1.0};
  double ya = 0.0, da = sun.disk_position(span.x(0.0));
  for (int k = 1; k <= kProbes; ++k) {
    const double yb = double(k) / kProbes;
    const double db = sun.disk_position(span.x(yb));
    for (double level : levels) {
      if (sun.point_sun && level != 0.0) continue;
      if ((da - level) * (db - level) >= 0.0) continue;
      double lo = ya, hi = yb;  // D - level changes sign on [lo, hi]
      const bool rising = db > da;
      for (int it = 0; it < 64 && hi - lo > 1e-14; ++it) {
        const double m = 0.5 * (lo + hi);
        ((sun.disk_position(span.x(m)) > level) == rising ? hi : lo) = m;
      }
      const double crossing = 0.5 * (lo + hi);
      points.push(crossing);
      if (level != 0.0) edges.push(crossing);
    }
    ya = yb;
    da = db;
  }
}

// Sorts `points`, then grades the pieces on either side of each disk edge
// toward it (lengths 3/4, 3/16, 3/64, 1/64 of the neighbour interval).
void grade_toward_disk_edges(SpanPoints& points, const SpanPoints& edges) {
  std::sort(points.y.begin(), points.y.begin() + points.count);
  const int sorted_count = points.count;
  for (int k = 0; k < sorted_count; ++k) {
    if (!edges.contains(points.y[k])) continue;
    for (int side : {-1, 1}) {
      const int j = k + side;
      if (j < 0 || j >= sorted_count) continue;
      const double length = points.y[j] - points.y[k];  // signed
      for (double fraction : {0.25, 0.0625, 0.015625}) points.push(points.y[k] + fraction * length);
    }
  }
  std::sort(points.y.begin(), points.y.begin() + points.count);
}

// One lit piece [a, b] (in y) of a span whose view optical depth from the
// camera to x(a) = xa is `depth`: adds its 8 Gauss-Legendre samples of eq. 1
// (before the sun's irradiance) to `out`. Next to a disk edge (map_start,
// map_end) the nodes use y = a + (b - a) s^2, analytic in s.
void add_lit_piece(const AtmosphereParams& p, const RayGeometry& g, const SunAlongRay& sun,
                   const Span& span, double a, double b, double xa, bool map_start, bool map_end,
                   const glm::dvec3& depth, ReferenceQuadrature q, SkyRadianceComponents& out) {
  const auto& rule = gauss_legendre<double, kOrder>();
  for (int j = 0; j < kOrder; ++j) {
    const double piece = b - a;
    const double node = 0.5 * (1.0 + rule.nodes[j]);  // in [0, 1]
    double y, weight;
    if (map_start && map_end) {  // cannot happen (D = 0 lies between), kept total
      const double theta = std::numbers::pi * node;
      y = a + 0.5 * piece * (1.0 - std::cos(theta));
      weight = rule.weights[j] * 0.25 * std::numbers::pi * piece * std::sin(theta);
    } else if (map_start || map_end) {
      y = map_start ? a + piece * node * node : b - piece * node * node;
      weight = rule.weights[j] * piece * node;  // (1/2) * 2 piece node
    } else {
      y = a + piece * node;
      weight = rule.weights[j] * 0.5 * piece;
    }
    const double x = span.x(y);
    weight *= span.dx_dy(y);
    const glm::dvec3 view_transmittance = glm::exp(-(depth + segment_optical_depth(p, g, xa, x)));
    const double hx = altitude_at(g, x);
    const glm::dvec3 common =
        weight * view_transmittance * sun_transmittance(p, hx, sun.zenith_cosine(x), q);
    out.rayleigh += common * rayleigh_scattering_coefficient(p, hx);
    out.mie += common * mie_scattering_coefficient(p, hx);
  }
}

// One span of the view ray: its pieces between the disk crossings, each cut
// into q.refinement parts; the lit ones are integrated into `out`, and every
// part's optical depth is added to `depth` (from the camera to the part's end).
void integrate_span(const AtmosphereParams& p, const RayGeometry& g, const SunAlongRay& sun,
                    const Span& span, ReferenceQuadrature q, glm::dvec3& depth,
                    SkyRadianceComponents& out) {
  SpanPoints points, edges;
  points.push(0.0);
  points.push(1.0);
  find_disk_crossings(sun, span, points, edges);
  grade_toward_disk_edges(points, edges);
  const int pieces = std::max(1, q.refinement);
  for (int k = 0; k + 1 < points.count; ++k) {
    const double ya = points.y[k], yb = points.y[k + 1];
    if (!(yb > ya)) continue;
    const double d_mid = sun.disk_position(span.x(0.5 * (ya + yb)));
    const bool lit = sun.point_sun ? d_mid > 0.0 : d_mid > -1.0;
    const bool edge_at_start = edges.contains(ya), edge_at_end = edges.contains(yb);
    const double len = (yb - ya) / pieces;
    for (int m = 0; m < pieces; ++m) {
      const double a = ya + m * len, b = m + 1 == pieces ? yb : ya + (m + 1) * len;
      const double xa = span.x(a), xb = span.x(b);
      const bool map_start = edge_at_start && m == 0;
      const bool map_end = edge_at_end && m + 1 == pieces;
      if (lit) add_lit_piece(p, g, sun, span, a, b, xa, map_start, map_end, depth, q, out);
      depth += segment_optical_depth(p, g, xa, xb);
    }
  }
}

}  // namespace

// Eq. 1 along the view ray: sum over samples of
//   I_s * g_sun(sample) * k rho(sample) * g_view(camera -> sample) * dt.
// g_view (eq. 3) at each sample is the optical depth accumulated over the
// previous pieces plus an 8-point integral from the piece start to the
// sample; g_sun (eq. 2) is a full sun_transmittance quadrature per sample.
//
// The integrand is not smooth everywhere, and the quadrature is placed so
// that each piece sees an analytic function (Gauss-Legendre then converges
// geometrically). Let D be the sun's elevation above the local horizon in
// sun radii. Each altitude segment is cut where the disk starts to set
// (D = +1), where its centre sets (D = 0, the kink of max(sun, horizon) in
// sun_transmittance) and where it has set (D = -1). At D = +-1 the disk
// fraction goes as (1 -+ D)^{3/2}: the pieces on either side are graded
// toward that point (lengths 3/4, 3/16, 3/64, 1/64 of the neighbour interval)
// and the innermost uses y = a + (b - a) s^2, analytic in s. Fully shadowed
// pieces (D < -1) contribute nothing but still attenuate.
SkyRadianceComponents inscattering_components(const AtmosphereParams& p, double camera_altitude,
                                              const glm::dvec3& view_dir, const glm::dvec3& sun_dir,
                                              double max_distance, ReferenceQuadrature q) {
  SkyRadianceComponents out;
  const double h = std::max(camera_altitude, 0.0);
  const glm::dvec3 v = glm::normalize(view_dir), s = glm::normalize(sun_dir);
  const double mu = std::clamp(v.y, -1.0, 1.0), mu_s = std::clamp(s.y, -1.0, 1.0);
  const double nu = std::clamp(glm::dot(v, s), -1.0, 1.0);
  const double R = p.ground_radius, r = R + h;
  const RayGeometry g = make_ray(R, h, mu);
  const RayInterval iv = atmosphere_interval(p, g, max_distance);
  if (iv.empty()) return out;

  const double radius = p.sun_angular_radius;
  const SunAlongRay sun{g, R, r, mu_s, nu, radius, !(radius > 0.0)};
  Breakpoints bp = altitude_breakpoints(p, g, iv);
  grade_toward_ground_branch_points(p, g, iv, bp);
  const bool camera_on_ground = h == 0.0 && iv.a == g.x_start;
  glm::dvec3 depth(0.0);  // optical depth from the camera to the current piece start

  for (int i = 0; i + 1 < bp.count; ++i) {
    Span span{bp.x[i], bp.x[i + 1], 0};
    if (!(span.x1 > span.x0)) continue;
    if (i == 0 && camera_on_ground)
      span.sqrt_end = -1;
    else if (i + 2 == bp.count && iv.hits_ground)
      span.sqrt_end = 1;
    integrate_span(p, g, sun, span, q, depth, out);
  }
  out.rayleigh *= p.sun_irradiance;
  out.mie *= p.sun_irradiance;
  return out;
}

SkyRadianceComponents sky_radiance_components(const AtmosphereParams& p, double camera_altitude,
                                              const glm::dvec3& view_dir, const glm::dvec3& sun_dir,
                                              ReferenceQuadrature q) {
  return inscattering_components(p, camera_altitude, view_dir, sun_dir, kInfiniteDistance, q);
}

glm::dvec3 apply_phase_functions(const AtmosphereParams& p, const SkyRadianceComponents& c,
                                 double cos_theta) {
  // Corrected eq. 4: R = F_r k_r rho_r + F_m k_m rho_m. The printed bracket,
  // F_r (k_r rho_r + F_m k_m rho_m), multiplies the Mie term by the Rayleigh
  // phase too, an erratum. The lambda^-4 dependence is in k_r, the
  // scattering coefficient, not in the phase function.
  return rayleigh_phase(cos_theta) * c.rayleigh + cornette_shanks_phase(cos_theta, p.mie_g) * c.mie;
}

glm::dvec3 sky_radiance(const AtmosphereParams& p, double camera_altitude,
                        const glm::dvec3& view_dir, const glm::dvec3& sun_dir,
                        ReferenceQuadrature q) {
  const glm::dvec3 v = glm::normalize(view_dir), s = glm::normalize(sun_dir);
  return apply_phase_functions(p, sky_radiance_components(p, camera_altitude, v, s, q),
                               std::clamp(glm::dot(v, s), -1.0, 1.0));
}

double altitude_of(const glm::dvec3& p, double R) {
  double d2_minus_R2 = p.x * p.x + p.z * p.z + p.y * (2.0 * R + p.y);
  double d = std::sqrt(p.x * p.x + p.z * p.z + (p.y + R) * (p.y + R));
  return d2_minus_R2 / (d + R);
}

}  // namespace shafts
