// Tests of the stable building blocks (engine/core/numerics.h). Each float test
// compares against the same formula evaluated in double from the same float
// inputs, and where a stable form replaces a textbook one, shows that the
// textbook one fails there (that is why the stable form exists).
#include "engine/core/numerics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>

namespace shafts {
namespace {

// For RecordProperty: 3 significant digits (std::to_string prints %f).
std::string sci(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

// --- one_minus_exp_neg_over_x ------------------------------------------------

TEST(NumericsOneMinusExpNegOverX, FloatMatchesDoubleFromTinyToLargeArguments) {
  for (float x : {1e-7f, 1e-3f, 1.0f, 50.0f}) {
    const double reference = -std::expm1(-double(x)) / double(x);
    const float value = one_minus_exp_neg_over_x(x);
    EXPECT_LT(relative_error(value, reference), 1e-6) << "x = " << x;
    RecordProperty("rel_error_x_" + sci(x), sci(relative_error(value, reference)));
  }
  EXPECT_EQ(one_minus_exp_neg_over_x(0.0f), 1.0f);
  EXPECT_EQ(one_minus_exp_neg_over_x(0.0), 1.0);
}

TEST(NumericsOneMinusExpNegOverX, NaiveFloatFormCancelsAtTinyArguments) {
  // Why the stable form: in float, 1 - e^{-1e-7} rounds to a multiple of
  // 2^-24 ~ 6e-8, so the direct quotient is ~19% off.
  const float x = 1e-7f;
  const float naive = (1.0f - std::exp(-x)) / x;
  const double reference = -std::expm1(-double(x)) / double(x);
  EXPECT_GT(relative_error(naive, reference), 0.1);
}

TEST(NumericsOneMinusExpNegOverX, DoubleMatchesSeries) {
  // Independent check in double: the Taylor series 1 - x/2 + x^2/6 - x^3/24.
  for (double x : {1e-12, 1e-6, 1e-4}) {
    const double series = 1.0 - x / 2.0 + x * x / 6.0 - x * x * x / 24.0;
    EXPECT_LT(relative_error(one_minus_exp_neg_over_x(x), series), 1e-15) << x;
  }
}

// --- phase functions ------------------------------------------------------------

TEST(NumericsPhaseDenominator, StaysAccurateInFloatNearTheForwardPeak) {
  const float g = 0.999f;
  double worst_stable = 0.0, worst_naive = 0.0;
  // cos(theta) from 1 down a few ulps and a little further.
  for (float c : {1.0f, std::nextafter(1.0f, 0.0f), 1.0f - 1e-6f, 1.0f - 1e-5f, 0.9999f, 0.999f}) {
    const double gd = g, cd = c;
    const double reference = 1.0 + gd * gd - 2.0 * gd * cd;  // exact enough in double
    const float stable = phase_denominator(g, c);
    const float naive = 1.0f + g * g - 2.0f * g * c;
    worst_stable = std::max(worst_stable, relative_error(stable, reference));
    worst_naive = std::max(worst_naive, relative_error(naive, reference));
  }
  RecordProperty("worst_stable", sci(worst_stable));
  RecordProperty("worst_naive", sci(worst_naive));
  EXPECT_LT(worst_stable, 1e-6);
  // The direct form subtracts numbers near 2 to get ~1e-6: far off.
  EXPECT_GT(worst_naive, 1e-2);
}

// Integral over the sphere of a phase function of cos(theta):
// 2 pi * integral over [-1, 1] dc, in t = 1 - c on a geometric grid from
// t = 1e-10 (the g = 0.99 forward peak has width (1 - g)^2 / 2g ~ 5e-5 in t),
// 8-point Gauss-Legendre per cell.
double integrate_over_sphere(const std::function<double(double)>& phase) {
  const auto integrand = [&](double t) { return phase(1.0 - t); };
  double sum = integrate_gauss_legendre<8>(integrand, 0.0, 1e-10);
  for (double t0 = 1e-10; t0 < 2.0;) {
    const double t1 = std::min(2.0, t0 * 1.2);
    sum += integrate_gauss_legendre<8>(integrand, t0, t1);
    t0 = t1;
  }
  return 2.0 * std::numbers::pi * sum;
}

TEST(NumericsPhase, RayleighIntegratesToOne) {
  const double integral = integrate_over_sphere([](double c) { return rayleigh_phase(c); });
  RecordProperty("integral_minus_one", sci(integral - 1.0));
  EXPECT_NEAR(integral, 1.0, 1e-4);
}

TEST(NumericsPhase, PrintedEq5IsNotNormalised) {
  // Documents the erratum in the paper's eq. 5: 3/(16 pi) (1 + cos theta)
  // integrates to 0.75, so it cannot be the Rayleigh phase function.
  const double integral =
      integrate_over_sphere([](double c) { return 3.0 / (16.0 * std::numbers::pi) * (1.0 + c); });
  EXPECT_NEAR(integral, 0.75, 1e-9);
}

TEST(NumericsPhase, CornetteShanksIntegratesToOne) {
  for (double g : {0.0, 0.76, 0.8, 0.99}) {
    const double integral =
        integrate_over_sphere([g](double c) { return cornette_shanks_phase(c, g); });
    RecordProperty("integral_minus_one_g_" + sci(g), sci(integral - 1.0));
    EXPECT_NEAR(integral, 1.0, 1e-4) << "g = " << g;
  }
}

TEST(NumericsPhase, CornetteShanksMatchesEq6DirectFormInDouble) {
  // The stable denominator is the same function as eq. 6's.
  for (double g : {0.0, 0.5, 0.8, 0.99})
    for (double c : {-1.0, -0.3, 0.0, 0.7, 0.99, 1.0}) {
      const double direct = 3.0 * (1.0 - g * g) / (8.0 * std::numbers::pi * (2.0 + g * g)) *
                            (1.0 + c * c) / std::pow(1.0 + g * g - 2.0 * g * c, 1.5);
      EXPECT_LT(relative_error(cornette_shanks_phase(c, g), direct), 1e-9) << g << " " << c;
    }
  // g = 0 is the Rayleigh phase.
  EXPECT_NEAR(cornette_shanks_phase(0.3, 0.0), rayleigh_phase(0.3), 1e-15);
}

// --- ray-sphere at planet radius in float -------------------------------------

constexpr double kR = 6360e3, kRtop = 6420e3;

TEST(NumericsRaySphere, HorizonAngleInFloatAtEyeHeight) {
  const double h = 1.7;
  // Double reference: angle of the horizon below the horizontal.
  const double reference = std::asin(std::sqrt(h * (2.0 * kR + h)) / (kR + h));
  const float Rf = float(kR), hf = float(h);
  const float stable = std::asin(-horizon_cosine(Rf, hf));
  const float stable_dip = horizon_dip(Rf, hf);
  RecordProperty("stable_rel_error", sci(relative_error(stable, reference)));
  EXPECT_LT(relative_error(stable, reference), 1e-3);
  EXPECT_LT(relative_error(stable_dip, reference), 1e-3);

  // Why: r = R + h in float is 6360001.5 (ulp 0.5 m), and r^2 - R^2 is a
  // difference of two numbers ~4e13 with ulp 4e6 to get ~2e7.
  const float r = Rf + hf;
  const float naive_acos = std::acos(Rf / r);                          // 5.6% off
  const float naive_sqrt = std::asin(std::sqrt(r * r - Rf * Rf) / r);  // 1.5% off
  RecordProperty("naive_acos_rel_error", sci(relative_error(naive_acos, reference)));
  RecordProperty("naive_sqrt_rel_error", sci(relative_error(naive_sqrt, reference)));
  EXPECT_GT(relative_error(naive_acos, reference), 1e-2);
  EXPECT_GT(relative_error(naive_sqrt, reference), 1e-2);
}

TEST(NumericsRaySphere, GroundHitAtTheHorizonInFloat) {
  const double h = 1.7;
  const double mu_h = horizon_cosine(kR, h);
  const float Rf = float(kR), hf = float(h);
  // Just below / above the horizon (0.1% of the dip angle, ~0.7 urad).
  EXPECT_TRUE(ray_hits_ground(Rf, hf, float(mu_h * 1.001)));
  EXPECT_FALSE(ray_hits_ground(Rf, hf, float(mu_h * 0.999)));
  EXPECT_LT(distance_to_ground(Rf, hf, float(mu_h * 0.999)), 0.0f);
  // Distances to the ground agree with double, including a shallow ray.
  for (double mu : {mu_h * 1.001, mu_h * 1.5, -0.01, -0.3, -1.0}) {
    const double reference = distance_to_ground(kR, h, mu);
    const float value = distance_to_ground(Rf, hf, float(mu));
    EXPECT_GT(reference, 0.0);
    EXPECT_LT(relative_error(value, reference), 2e-3) << "mu = " << mu;
  }
  // Independent check in double: vertical, and the hit point is on the ground.
  EXPECT_NEAR(distance_to_ground(kR, h, -1.0), h, 1e-9);
  const double t = distance_to_ground(kR, h, mu_h * 1.5);
  EXPECT_NEAR(altitude_along_ray(kR, h, mu_h * 1.5, t), 0.0, 1e-6);
}

TEST(NumericsRaySphere, DistanceToTopInFloat) {
  for (double h : {0.0, 1.7, 1000.0, 30000.0})
    for (double mu : {-0.5, -0.01, 0.0, 0.01, 0.5, 1.0}) {
      const double reference = distance_to_top_sphere(kR, kRtop, h, mu);
      const float value = distance_to_top_sphere(float(kR), float(kRtop), float(h), float(mu));
      EXPECT_LT(relative_error(value, reference), 1e-5) << h << " " << mu;
      // The exit point is on the top sphere (double).
      EXPECT_NEAR(altitude_along_ray(kR, h, mu, reference), kRtop - kR, 1e-6);
    }
  // Independent closed forms: vertical and horizontal.
  EXPECT_NEAR(distance_to_top_sphere(kR, kRtop, 1000.0, 1.0), kRtop - kR - 1000.0, 1e-6);
  EXPECT_NEAR(distance_to_top_sphere(kR, kRtop, 1000.0, 0.0),
              std::sqrt(kRtop * kRtop - (kR + 1000.0) * (kR + 1000.0)), 1e-6);
}

TEST(NumericsRaySphere, AltitudeAlongRayInFloatKeepsCentimetres) {
  const double h = 1.7;
  for (double mu : {0.0, 0.01, -0.0005})
    for (double t : {1.0, 100.0, 1e3, 1e4, 1e5}) {
      if (ray_hits_ground(kR, h, mu) && t > distance_to_ground(kR, h, mu)) continue;
      const double reference = altitude_along_ray(kR, h, mu, t);
      const float value = altitude_along_ray(float(kR), float(h), float(mu), float(t));
      EXPECT_NEAR(value, reference, 0.01 + 1e-6 * reference) << mu << " " << t;
    }
  // Independent check: sqrt(r^2 + t^2 + 2 r mu t) - R in long double.
  const long double r = kR + 1000.0L, t = 50e3L, mu = 0.02L;
  const long double expected = std::sqrt(r * r + t * t + 2 * r * mu * t) - kR;
  EXPECT_NEAR(altitude_along_ray(kR, 1000.0, 0.02, 50e3), double(expected), 1e-6);
}

TEST(NumericsRaySphere, ZenithCosineAlongRay) {
  // A horizontal ray from the ground: at distance t the local zenith has
  // turned by atan(t / R), so the ray's own zenith cosine is sin of that.
  const double t = 100e3;
  const double r_t = kR + altitude_along_ray(kR, 0.0, 0.0, t);
  EXPECT_NEAR(zenith_cosine_along_ray(kR, r_t, 0.0, 1.0, t), std::sin(std::atan(t / kR)), 1e-12);
  // A vertical sun stays at cos = R / r_t as seen from there.
  EXPECT_NEAR(zenith_cosine_along_ray(kR, r_t, 1.0, 0.0, t), kR / r_t, 1e-12);
}

// --- sun disk -------------------------------------------------------------------

TEST(NumericsVisibleDiskFraction, MatchesCircularSegmentArea) {
  const double radius = 0.004675;
  EXPECT_EQ(visible_disk_fraction(-radius * 1.01, radius), 0.0);
  EXPECT_EQ(visible_disk_fraction(radius * 1.01, radius), 1.0);
  EXPECT_NEAR(visible_disk_fraction(0.0, radius), 0.5, 1e-15);
  // Independent: count points of a fine grid on the unit disk above y = -d.
  for (double d : {-0.8, -0.3, 0.2, 0.9}) {
    const int n = 2000;
    long inside = 0, above = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double x = -1.0 + (i + 0.5) * 2.0 / n, y = -1.0 + (j + 0.5) * 2.0 / n;
        if (x * x + y * y > 1.0) continue;
        ++inside;
        above += y > -d;
      }
    EXPECT_NEAR(visible_disk_fraction(d * radius, radius), double(above) / inside, 1e-3) << d;
  }
  // Point sun: a step.
  EXPECT_EQ(visible_disk_fraction(1e-9, 0.0), 1.0);
  EXPECT_EQ(visible_disk_fraction(-1e-9, 0.0), 0.0);
}

// --- quadrature -------------------------------------------------------------------

TEST(NumericsGaussLegendre, EightPointsAreExactToDegreeFifteen) {
  const auto& rule = gauss_legendre<double, 8>();
  double weight_sum = 0.0;
  for (double w : rule.weights) weight_sum += w;
  EXPECT_NEAR(weight_sum, 2.0, 1e-14);
  for (int degree = 0; degree <= 15; ++degree) {
    const double value =
        integrate_gauss_legendre<8>([degree](double x) { return std::pow(x, degree); }, 0.0, 1.0);
    EXPECT_NEAR(value, 1.0 / (degree + 1), 1e-14) << degree;
  }
  // Degree 16 is not exact (so the test above can tell).
  EXPECT_GT(
      std::abs(integrate_gauss_legendre<8>([](double x) { return std::pow(x, 16); }, 0.0, 1.0) -
               1.0 / 17.0),
      1e-12);
}

// --- GLSL mirror --------------------------------------------------------------

TEST(NumericsGlsl, AtmosphereGlslDefinesTheSameFunctionsInFloat) {
  // glsl/atmosphere.glsl mirrors this header for the GPU under the same names
  // (its float accuracy is the same analysis as the float tests above).
  std::ifstream file(std::string(SHAFTS_SOURCE_DIR) + "/glsl/atmosphere.glsl");
  ASSERT_TRUE(file.good());
  std::stringstream text;
  text << file.rdbuf();
  const std::string source = text.str();
  for (const char* signature :
       {"float one_minus_exp_neg_over_x(float x)",
        "float phase_denominator(float g, float cos_theta)",
        "float rayleigh_phase(float cos_theta)",
        "float cornette_shanks_phase(float cos_theta, float g)",
        "float radius_squared_difference(float R, float h_a, float h_b)",
        "float horizon_cosine(float R, float h)", "float horizon_dip(float R, float h)",
        "bool ray_hits_ground(float R, float h, float mu)",
        "float distance_to_ground(float R, float h, float mu)",
        "float distance_to_top_sphere(float R, float R_top, float h, float mu)",
        "float altitude_along_ray(float R, float h, float mu, float t)",
        "float zenith_cosine_along_ray(float r_start, float r_at_t, float mu_d, float nu, float t)",
        "float visible_disk_fraction(float elevation_above_horizon, float radius)",
        "float rayleigh_density(Atmosphere atmo, float h)",
        "float mie_density(Atmosphere atmo, float h)",
        "vec3 rayleigh_scattering_coefficient(Atmosphere atmo, float h)",
        "float mie_scattering_coefficient(Atmosphere atmo, float h)",
        "vec3 extinction_coefficient(Atmosphere atmo, float h)", "#ifndef SHAFTS_ATMOSPHERE_GLSL"})
    EXPECT_NE(source.find(signature), std::string::npos) << signature;
}

}  // namespace
}  // namespace shafts
