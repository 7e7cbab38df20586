// Numerically stable building blocks for the paper's atmosphere (§4, eq. 1-6),
// templated so that the same formula runs in double (the CPU reference) and in
// float (what the GPU sees; glsl/atmosphere.glsl has the same functions under
// the same names). Each function exists because its textbook form loses
// precision somewhere we need it: near x = 0, near g = 1, or at planet radius.
//
// Geometry conventions: a point is given by its altitude h above a sphere of
// radius R (the ground), kept apart from its radius r = R + h, because in
// float r has an ulp of 0.5 m at R = 6360 km and so cannot carry the altitude
// of a camera 1.7 m above the ground. mu is the cosine of the angle between a
// direction and the local zenith.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace shafts {

// (1 - e^{-x}) / x, the mean of e^{-s} over s in [0, x]: the transmittance
// average over a homogeneous segment of optical depth x. The direct form
// cancels for small x (in float it is 19% off at x = 1e-7 and 0/0 at x = 0);
// expm1 is exact there. The limit at x = 0 is 1.
template <class T>
T one_minus_exp_neg_over_x(T x) {
  if (x == T(0)) return T(1);
  return -std::expm1(-x) / x;
}

// The phase functions' denominator 1 + g^2 - 2 g cos(theta), rearranged as
// (1 - g)^2 + 2 g (1 - cos(theta)). Both terms are non-negative and each is
// formed without cancellation (1 - cos is exact for cos in [0.5, 1] by
// Sterbenz), so it stays accurate in float for g near 1 looking at the sun,
// where the direct form subtracts two numbers close to 2 to get ~1e-6.
template <class T>
T phase_denominator(T g, T cos_theta) {
  const T one_minus_g = T(1) - g;
  return one_minus_g * one_minus_g + T(2) * g * (T(1) - cos_theta);
}

// Rayleigh phase function, normalised to 1 over the sphere (1/sr).
// Erratum: the paper's eq. 5 prints 3/(16 pi) (1 + cos theta), which
// integrates to 0.75 over the sphere and is not symmetric forward/backward;
// the Rayleigh phase function is 3/(16 pi) (1 + cos^2 theta).
template <class T>
T rayleigh_phase(T cos_theta) {
  return T(3) / (T(16) * std::numbers::pi_v<T>)*(T(1) + cos_theta * cos_theta);
}

// Cornette-Shanks phase function (the paper's eq. 6, "improved
// Henyey-Greenstein"), normalised to 1 over the sphere (1/sr), with the
// denominator in its stable form. g is the asymmetry parameter.
template <class T>
T cornette_shanks_phase(T cos_theta, T g) {
  const T one_minus_g2 = (T(1) - g) * (T(1) + g);
  const T d = phase_denominator(g, cos_theta);
  return T(3) * one_minus_g2 / (T(8) * std::numbers::pi_v<T> * (T(2) + g * g)) *
         (T(1) + cos_theta * cos_theta) / (d * std::sqrt(d));
}

// (R + h_a)^2 - (R + h_b)^2 = (h_a - h_b)(2R + h_a + h_b), formed from the
// altitudes: the difference of the squared radii would cancel to nothing in
// float (the ulp of (6360 km)^2 is 4e6 m^2).
template <class T>
T radius_squared_difference(T R, T h_a, T h_b) {
  return (h_a - h_b) * (T(2) * R + h_a + h_b);
}

// Cosine of the zenith angle of the geometric horizon seen from altitude h:
// mu_h = -sqrt(h (2R + h)) / (R + h). Directions with mu < mu_h hit the ground.
template <class T>
T horizon_cosine(T R, T h) {
  h = std::max(h, T(0));
  return -std::sqrt(h * (T(2) * R + h)) / (R + h);
}

// Angle (radians, >= 0) by which the horizon seen from altitude h lies below
// the local horizontal: asin(-mu_h), written as atan2 so that it keeps full
// relative precision for small h.
template <class T>
T horizon_dip(T R, T h) {
  h = std::max(h, T(0));
  return std::atan2(std::sqrt(h * (T(2) * R + h)), R);
}

// Whether a ray from altitude h >= 0 with zenith cosine mu hits the ground
// sphere: it points below the horizon. Written as mu^2 r^2 > h (2R + h) so
// that it needs no square root and no cancelling difference of radii.
template <class T>
bool ray_hits_ground(T R, T h, T mu) {
  h = std::max(h, T(0));
  const T r = R + h;
  return mu < T(0) && (r * mu) * (r * mu) > h * (T(2) * R + h);
}

// Distance from altitude h >= 0 along mu to the ground sphere, or -1 when the
// ray misses it. Ray-sphere: t^2 + 2 b t + c = 0 with b = r mu and
// c = r^2 - R^2 = h (2R + h) (from the altitude, not from r). The near root is
// taken as c / q with q = -(b + sign(b) sqrt(b^2 - c)): the textbook
// -b - sqrt(b^2 - c) cancels for shallow rays.
template <class T>
T distance_to_ground(T R, T h, T mu) {
  h = std::max(h, T(0));
  const T r = R + h;
  const T b = r * mu;
  const T c = h * (T(2) * R + h);
  const T disc = b * b - c;
  if (mu >= T(0) || disc < T(0)) return T(-1);
  const T q = -b + std::sqrt(disc);  // b < 0: q = -(b + sign(b) sqrt(disc)) > 0
  return q > T(0) ? c / q : T(0);
}

// Distance from altitude h, inside a concentric sphere of radius R_top, along
// mu to where the ray leaves that sphere (the far root of the ray-sphere
// quadratic), in stable form. h_top = R_top - R is exact by Sterbenz
// (R <= R_top <= 2R). Returns 0 if the point is on or outside the sphere and
// pointing out; a point outside pointing in gets its far intersection.
template <class T>
T distance_to_top_sphere(T R, T R_top, T h, T mu) {
  const T h_top = R_top - R;
  const T r = R + h;
  const T b = r * mu;
  const T c = radius_squared_difference(R, h, h_top);  // r^2 - R_top^2
  const T disc = b * b - c;
  if (disc < T(0)) return T(0);
  const T root = std::sqrt(disc);
  // Far root: for b < 0 it is q = -b + root; for b >= 0, c / q with
  // q = -(b + root) (no cancellation in either).
  if (b < T(0)) return -b + root;
  const T q = -(b + root);
  return q < T(0) ? std::max(c / q, T(0)) : T(0);
}

// Altitude at distance t along the ray from altitude h with zenith cosine mu:
// r(t)^2 - R^2 = h (2R + h) + t (t + 2 r mu), divided by r(t) + R, so the
// result keeps centimetre precision in float near the ground.
template <class T>
T altitude_along_ray(T R, T h, T mu, T t) {
  const T r = R + h;
  const T num = h * (T(2) * R + h) + t * (t + T(2) * r * mu);
  const T r_t = std::sqrt(std::max(r * r + t * (t + T(2) * r * mu), T(0)));
  return num / (r_t + R);
}

// Zenith cosine, at distance t along a ray that starts at radius r_start, of a
// fixed direction d (for the ray's own direction: mu_d = mu, nu = 1; for the
// distant sun: mu_d = mu_sun, nu = dot(ray, sun)). The local zenith at the
// point is (r_start * up + t * ray) / r_at_t.
template <class T>
T zenith_cosine_along_ray(T r_start, T r_at_t, T mu_d, T nu, T t) {
  return std::clamp((r_start * mu_d + t * nu) / r_at_t, T(-1), T(1));
}

// Fraction of a disk of angular radius `radius` whose centre is
// `elevation_above_horizon` (radians, signed) above a straight horizon line:
// with d = clamp(e / radius, -1, 1) the circular-segment area over pi,
// f = 1/2 + (d sqrt(1 - d^2) + asin d) / pi. Continuous and monotonic from 0
// (set) to 1 (risen); used to make sunlight fade out smoothly at sunset.
template <class T>
T visible_disk_fraction(T elevation_above_horizon, T radius) {
  if (!(radius > T(0))) return elevation_above_horizon >= T(0) ? T(1) : T(0);
  const T d = std::clamp(elevation_above_horizon / radius, T(-1), T(1));
  return std::clamp(T(0.5) + (d * std::sqrt(T(1) - d * d) + std::asin(d)) / std::numbers::pi_v<T>,
                    T(0), T(1));
}

// --- CPU only (the reference quadrature; not mirrored in GLSL) -------------

// N-point Gauss-Legendre rule on [-1, 1]: nodes are the roots of P_N, found by
// Newton's method from the Chebyshev-like initial guesses (in double, then
// rounded to T). Exact for polynomials of degree 2N - 1.
template <class T, int N>
struct GaussLegendreRule {
  std::array<T, N> nodes{};
  std::array<T, N> weights{};
};

template <class T, int N>
GaussLegendreRule<T, N> make_gauss_legendre_rule() {
  static_assert(N >= 1);
  GaussLegendreRule<T, N> rule;
  for (int i = 0; i < N; ++i) {
    double x = std::cos(std::numbers::pi * (i + 0.75) / (N + 0.5));
    double dp = 1.0;
    for (int iter = 0; iter < 100; ++iter) {
      double p0 = 1.0, p1 = x;  // P_0, P_1
      for (int k = 2; k <= N; ++k) {
        const double pk = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = pk;
      }
      // p1 = P_N(x), p0 = P_{N-1}(x); P_N'(x) = N (x P_N - P_{N-1}) / (x^2 - 1).
      dp = N * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    rule.nodes[i] = T(x);
    rule.weights[i] = T(2.0 / ((1.0 - x * x) * dp * dp));
  }
  return rule;
}

// The rule, computed once (thread-safe static initialisation).
template <class T, int N>
const GaussLegendreRule<T, N>& gauss_legendre() {
  static const GaussLegendreRule<T, N> rule = make_gauss_legendre_rule<T, N>();
  return rule;
}

// Integral of f over [a, b] with the N-point rule. f may return a scalar or a
// vector type (anything with + and * by T).
template <int N, class T, class F>
auto integrate_gauss_legendre(F&& f, T a, T b) {
  const auto& rule = gauss_legendre<T, N>();
  const T half = T(0.5) * (b - a), mid = T(0.5) * (a + b);
  auto sum = rule.weights[0] * f(mid + half * rule.nodes[0]);
  for (int i = 1; i < N; ++i) sum += rule.weights[i] * f(mid + half * rule.nodes[i]);
  return sum * half;
}

}  // namespace shafts
