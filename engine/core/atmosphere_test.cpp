// Tests of the double-precision reference atmosphere (engine/core/atmosphere.h):
// against closed forms where the physics has one, against brute-force
// integrations written here independently, under refinement of its own
// quadrature, and for the properties the GPU comparison relies on (finite,
// non-negative, continuous through sunset, symmetric about the sun's plane).
#include "engine/core/atmosphere.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "engine/core/numerics.h"

namespace shafts {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// For RecordProperty: 3 significant digits (std::to_string prints %f).
std::string sci(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

double relative_error(double value, double reference) {
  return std::abs(value - reference) / std::abs(reference);
}

// Unit vector at elevation `elevation` above the horizontal, azimuth
// `azimuth` from +X toward +Z.
glm::dvec3 direction(double elevation, double azimuth) {
  return {std::cos(elevation) * std::cos(azimuth), std::sin(elevation),
          std::cos(elevation) * std::sin(azimuth)};
}

glm::dvec3 direction_from_mu(double mu, double azimuth) {
  const double s = std::sqrt(std::max(0.0, 1.0 - mu * mu));
  return {s * std::cos(azimuth), mu, s * std::sin(azimuth)};
}

// --- Medium -------------------------------------------------------------------

TEST(AtmosphereMedium, ExtinctionUsesMieExtinctionNotScattering) {
  const AtmosphereParams p;
  const double h = 700.0;
  const glm::dvec3 expected = p.rayleigh_scattering * std::exp(-h / p.rayleigh_scale_height) +
                              p.mie_extinction * std::exp(-h / p.mie_scale_height);
  const glm::dvec3 value = extinction_coefficient(p, h);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(value[c], expected[c], 1e-18);
  EXPECT_GT(p.mie_extinction, p.mie_scattering);  // aerosols absorb
  EXPECT_NEAR(mie_scattering_coefficient(p, h),
              p.mie_scattering * std::exp(-h / p.mie_scale_height), 1e-18);
}

// --- Transmittance ------------------------------------------------------------

TEST(AtmosphereTransmittance, VerticalMatchesClosedForm) {
  AtmosphereParams hazy;  // a second medium, so the check is not tuned to one
  hazy.mie_scattering = 2e-5;
  hazy.mie_extinction = 2.2e-5;
  hazy.mie_scale_height = 800.0;
  for (const AtmosphereParams& p : {AtmosphereParams{}, hazy})
    for (int c = 0; c < 3; ++c) {
      const double quadrature = transmittance(p, 0.0, 1.0)[c];
      const double closed = vertical_transmittance_closed_form(p, c);
      RecordProperty("rel_error_channel_" + sci(c), sci(relative_error(quadrature, closed)));
      EXPECT_LT(relative_error(quadrature, closed), 1e-4) << "channel " << c;
      EXPECT_LT(relative_error(quadrature, closed), 1e-12) << "channel " << c;  // as measured
    }
}

TEST(AtmosphereTransmittance, SlantPathsMatchBruteForceMidpointSum) {
  // Independent integration: 200000-step midpoint sum along the ray using
  // the numerics.h ray geometry, including the horizontal ray from the
  // ground (the longest, ~900 km) and one from 10 km looking below the
  // horizontal.
  const AtmosphereParams p;
  struct Case {
    double h, mu;
  };
  for (const Case k : {Case{0.0, 0.0}, Case{1.7, 0.05}, Case{10e3, -0.03}, Case{1000.0, 0.3}}) {
    const double R = p.ground_radius;
    const double length = distance_to_top_sphere(R, p.top_radius, k.h, k.mu);
    const int n = 200000;
    const double dt = length / n;
    glm::dvec3 depth(0.0);
    for (int i = 0; i < n; ++i)
      depth += extinction_coefficient(p, altitude_along_ray(R, k.h, k.mu, (i + 0.5) * dt)) * dt;
    const glm::dvec3 value = optical_depth_along_ray(p, k.h, k.mu);
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(relative_error(value[c], depth[c]), 1e-6) << k.h << " " << k.mu << " ch " << c;
  }
}

TEST(AtmosphereTransmittance, ConvergedUnderRefinement) {
  const AtmosphereParams p;
  const double mu_h = horizon_cosine(p.ground_radius, 1000.0);
  for (double h : {0.0, 1.7, 1000.0, 10e3})
    for (double mu : {1.0, 0.3, 0.02, 0.0, mu_h + 1e-6, -0.01}) {
      const glm::dvec3 a = transmittance(p, h, mu), b = transmittance(p, h, mu, {2});
      for (int c = 0; c < 3; ++c) {
        if (b[c] == 0.0) {
          EXPECT_EQ(a[c], 0.0);
          continue;
        }
        EXPECT_LT(relative_error(a[c], b[c]), 1e-10) << h << " " << mu;
      }
    }
}

TEST(AtmosphereTransmittance, ZeroIntoTheGroundOneOutsideTheAtmosphere) {
  const AtmosphereParams p;
  EXPECT_EQ(transmittance(p, 1000.0, -0.5), glm::dvec3(0.0));
  EXPECT_EQ(transmittance(p, 1.7, horizon_cosine(p.ground_radius, 1.7) * 1.01), glm::dvec3(0.0));
  EXPECT_GT(transmittance(p, 1.7, horizon_cosine(p.ground_radius, 1.7) * 0.99).x, 0.0);
  // Above the top, looking up: nothing in the way.
  EXPECT_EQ(transmittance(p, 100e3, 0.5), glm::dvec3(1.0));
}

TEST(AtmosphereTransmittance, OpticalDepthOverADistanceAddsUp) {
  const AtmosphereParams p;
  const double h = 1.7, mu = 0.01, t = 40e3;
  const glm::dvec3 first = optical_depth_along_ray(p, h, mu, t);
  // The rest, from the point at distance t along the same ray.
  const double R = p.ground_radius;
  const double h_t = altitude_along_ray(R, h, mu, t);
  const double mu_t = zenith_cosine_along_ray(R + h, R + h_t, mu, 1.0, t);
  const glm::dvec3 rest = optical_depth_along_ray(p, h_t, mu_t);
  const glm::dvec3 total = optical_depth_along_ray(p, h, mu);
  for (int c = 0; c < 3; ++c) EXPECT_LT(relative_error(first[c] + rest[c], total[c]), 1e-10);
}

// --- Sun transmittance (g_sun, eq. 2) ---------------------------------------------

TEST(AtmosphereSunTransmittance, EqualsTransmittanceWhileTheWholeDiskIsUp) {
  const AtmosphereParams p;
  for (double h : {0.0, 1000.0, 10e3})
    for (double mu_s : {1.0, 0.5, 0.05, 0.01}) {
      const glm::dvec3 a = sun_transmittance(p, h, mu_s), b = transmittance(p, h, mu_s);
      for (int c = 0; c < 3; ++c) EXPECT_LT(relative_error(a[c], b[c]), 1e-12) << h << " " << mu_s;
    }
  // From 10 km the horizon is 3.2 deg down: a sun 1 deg below the horizontal
  // is still fully up, and its ray passes its perigee ahead.
  const double mu_s = std::sin(-1.0 * kDeg);
  EXPECT_LT(relative_error(sun_transmittance(p, 10e3, mu_s).z, transmittance(p, 10e3, mu_s).z),
            1e-12);
}

// Sweeps the sun from -5 to +5 deg in 0.001 deg steps and returns the largest
// change of any channel between neighbours; fails on NaN or negative values.
double largest_step_through_sunset(const AtmosphereParams& p, double h) {
  double largest = 0.0;
  glm::dvec3 previous(0.0);
  for (int i = 0; i <= 10000; ++i) {
    const double elevation = (-5.0 + i * 0.001) * kDeg;
    const glm::dvec3 value = sun_transmittance(p, h, std::sin(elevation));
    for (int c = 0; c < 3; ++c) {
      EXPECT_TRUE(std::isfinite(value[c])) << "h " << h << " elevation " << elevation;
      EXPECT_GE(value[c], 0.0);
      EXPECT_LE(value[c], 1.0);
      if (i > 0) largest = std::max(largest, std::abs(value[c] - previous[c]));
    }
    previous = value;
  }
  return largest;
}

TEST(AtmosphereSunTransmittance, ContinuousThroughSunset) {
  // The bound: the disk (0.535 deg across) sets over 535 steps, and g_sun at
  // the horizon is at most ~0.3 (10 km, red), so a smooth fade moves < 1e-3
  // per step; a point sun would jump by the whole grazing value.
  const AtmosphereParams p;
  for (double h : {0.0, 1000.0, 10e3}) {
    const double step = largest_step_through_sunset(p, h);
    RecordProperty("largest_step_h_" + std::to_string(int(h)), sci(step));
    std::cout << "[ measured ] h = " << h << " m: largest g_sun step per 0.001 deg = " << step
              << "\n";
    EXPECT_LT(step, 2e-3) << "h = " << h;
  }
}

TEST(AtmosphereSunTransmittance, PointSunWouldJumpAtTheHorizon) {
  // Documents the modelling decision: without the disk, g_sun jumps.
  AtmosphereParams point_sun;
  point_sun.sun_angular_radius = 0.0;
  EXPECT_GT(largest_step_through_sunset(point_sun, 0.0), 2e-2);
}

TEST(AtmosphereSunTransmittance, ZeroWellBelowTheHorizon) {
  const AtmosphereParams p;
  for (double h : {0.0, 1000.0, 10e3}) {
    const double dip = horizon_dip(p.ground_radius, h);
    const double just_set = -dip - 1.01 * p.sun_angular_radius;
    EXPECT_EQ(sun_transmittance(p, h, std::sin(just_set)), glm::dvec3(0.0)) << h;
    EXPECT_EQ(sun_transmittance(p, h, std::sin(-5.0 * kDeg)), glm::dvec3(0.0)) << h;
    // Half set: half the disk times the grazing transmittance.
    const glm::dvec3 half = sun_transmittance(p, h, std::sin(-dip));
    const glm::dvec3 grazing =
        sun_transmittance(p, h, std::sin(-dip + 1.01 * p.sun_angular_radius));
    EXPECT_GT(half.x, 0.0);
    EXPECT_LT(half.x, grazing.x);
  }
}

// --- Sky radiance (eq. 1, corrected eq. 4) ------------------------------------------

TEST(AtmosphereSky, ZenithSunZenithViewMatchesClosedForm) {
  // Looking straight up with the sun at the zenith, the sun ray from every
  // sample runs along the view ray, so g_sun * g_view = T(camera -> top) is
  // constant and eq. 1 has a closed form:
  //   I_s T [F_r(1) k_r H_r (e^{-h/H_r} - e^{-h_top/H_r}) + F_m(1) k_m H_m (...)].
  // This checks the phase functions are applied per component (the printed
  // eq. 4 would multiply the Mie term by F_r as well).
  const AtmosphereParams p;
  const double h_top = p.top_radius - p.ground_radius;
  for (double h : {0.0, 1.7, 2000.0}) {
    const auto column = [&](double H) { return H * (std::exp(-h / H) - std::exp(-h_top / H)); };
    const double rayleigh_column = column(p.rayleigh_scale_height);
    const double mie_column = column(p.mie_scale_height);
    const glm::dvec3 value = sky_radiance(p, h, {0, 1, 0}, {0, 1, 0});
    for (int c = 0; c < 3; ++c) {
      const double T =
          std::exp(-(p.rayleigh_scattering[c] * rayleigh_column + p.mie_extinction * mie_column));
      const double expected = p.sun_irradiance[c] * T *
                              (rayleigh_phase(1.0) * p.rayleigh_scattering[c] * rayleigh_column +
                               cornette_shanks_phase(1.0, p.mie_g) * p.mie_scattering * mie_column);
      EXPECT_LT(relative_error(value[c], expected), 1e-9) << "h " << h << " ch " << c;
    }
  }
}

TEST(AtmosphereSky, LookingAtTheSunFactorisesIntoTransmittanceTimesColumns) {
  // Any view straight at a (well risen) sun: g_sun * g_view is again the
  // transmittance from the camera to the top along that line, so the sky is
  // I_s T(h, mu) (F_r(1) k_r N_r + F_m(1) k_m N_m), with N the density
  // columns along the ray (optical depths of a unit-coefficient medium).
  AtmosphereParams p;
  p.sun_irradiance = {1.5, 1.0, 0.7};
  for (double elevation_deg : {2.0, 10.0, 40.0})
    for (double h : {1.7, 3000.0}) {
      const glm::dvec3 sun = direction(elevation_deg * kDeg, 0.4);
      const double mu = sun.y;
      AtmosphereParams unit_rayleigh = p, unit_mie = p;
      unit_rayleigh.rayleigh_scattering = glm::dvec3(1.0);
      unit_rayleigh.mie_extinction = 0.0;
      unit_mie.rayleigh_scattering = glm::dvec3(0.0);
      unit_mie.mie_extinction = 1.0;
      const double N_r = optical_depth_along_ray(unit_rayleigh, h, mu).x;
      const double N_m = optical_depth_along_ray(unit_mie, h, mu).x;
      const glm::dvec3 T = transmittance(p, h, mu);
      const glm::dvec3 value = sky_radiance(p, h, sun, sun);
      for (int c = 0; c < 3; ++c) {
        const double expected = p.sun_irradiance[c] * T[c] *
                                (rayleigh_phase(1.0) * p.rayleigh_scattering[c] * N_r +
                                 cornette_shanks_phase(1.0, p.mie_g) * p.mie_scattering * N_m);
        EXPECT_LT(relative_error(value[c], expected), 1e-9) << elevation_deg << " " << h;
      }
    }
}

// Eq. 1 by brute force, written independently of the reference's quadrature:
// an n-step midpoint sum along the view ray, g_view accumulated step by step,
// the sun's zenith cosine from the numerics.h ray geometry, g_sun from
// sun_transmittance.
glm::dvec3 brute_force_sky(const AtmosphereParams& p, double h, const glm::dvec3& view,
                           const glm::dvec3& sun, int n) {
  const double R = p.ground_radius, mu = view.y, nu = glm::dot(view, sun);
  const double length = ray_hits_ground(R, h, mu) ? distance_to_ground(R, h, mu)
                                                  : distance_to_top_sphere(R, p.top_radius, h, mu);
  const double dt = length / n;
  glm::dvec3 depth(0.0), rayleigh(0.0), mie(0.0);
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * dt;
    const double h_t = altitude_along_ray(R, h, mu, t);
    const glm::dvec3 sigma = extinction_coefficient(p, h_t);
    const glm::dvec3 view_transmittance = glm::exp(-(depth + 0.5 * dt * sigma));
    depth += dt * sigma;
    const double mu_s = zenith_cosine_along_ray(R + h, R + h_t, sun.y, nu, t);
    const glm::dvec3 common = dt * view_transmittance * sun_transmittance(p, h_t, mu_s);
    rayleigh += common * p.rayleigh_scattering * std::exp(-h_t / p.rayleigh_scale_height);
    mie += common * p.mie_scattering * std::exp(-h_t / p.mie_scale_height);
  }
  return p.sun_irradiance *
         (rayleigh_phase(nu) * rayleigh + cornette_shanks_phase(nu, p.mie_g) * mie);
}

TEST(AtmosphereSky, MatchesBruteForceIntegration) {
  const AtmosphereParams p;
  struct Case {
    double h, sun_elevation_deg, view_elevation_deg, view_azimuth;
  };
  for (const Case k : {Case{1.7, 10.0, 5.0, 2.0}, Case{1.7, 30.0, 60.0, 0.5},
                       Case{1000.0, 0.1, 1.0, 2.5},        // sun partly set seen from the samples
                       Case{1000.0, -2.0, 8.0, 0.3},       // through the Earth's shadow edge
                       Case{5000.0, 20.0, -10.0, 1.0}}) {  // down to the (black) ground
    const glm::dvec3 view = direction(k.view_elevation_deg * kDeg, k.view_azimuth);
    const glm::dvec3 sun = direction(k.sun_elevation_deg * kDeg, 0.0);
    const glm::dvec3 reference = sky_radiance(p, k.h, view, sun);
    const glm::dvec3 brute = brute_force_sky(p, k.h, view, sun, 40000);
    for (int c = 0; c < 3; ++c)
      EXPECT_LT(relative_error(reference[c], brute[c]), 1e-4)
          << "h " << k.h << " sun " << k.sun_elevation_deg << " view " << k.view_elevation_deg
          << " ch " << c;
  }
}

// Camera altitudes, sun elevations and view zenith cosines that the GPU
// comparisons use, including the horizon (exactly, and just above/below).
std::vector<double> camera_altitudes() { return {0.0, 1.7, 1000.0, 10e3}; }
std::vector<double> sun_elevations_deg() {
  return {-5.0, -2.0, -0.5, -0.27, 0.0, 0.1, 0.27, 0.5, 2.0, 5.0, 10.0, 30.0, 60.0, 90.0};
}
std::vector<double> view_mus(const AtmosphereParams& p, double h) {
  const double mu_h = horizon_cosine(p.ground_radius, h);
  return {-1.0, -0.3, mu_h - 1e-6, mu_h, mu_h + 1e-6, 0.0, 0.005, 0.05, 0.3, 1.0};
}

TEST(AtmosphereSky, FiniteAndNonNegativeEverywhere) {
  const AtmosphereParams p;
  int calls = 0;
  for (double h : camera_altitudes())
    for (double sun_deg : sun_elevations_deg())
      for (double mu : view_mus(p, h))
        for (double azimuth : {0.0, 1.6, std::numbers::pi}) {
          const glm::dvec3 value =
              sky_radiance(p, h, direction_from_mu(mu, azimuth), direction(sun_deg * kDeg, 0.0));
          ++calls;
          for (int c = 0; c < 3; ++c) {
            EXPECT_TRUE(std::isfinite(value[c])) << h << " " << sun_deg << " " << mu;
            EXPECT_GE(value[c], 0.0) << h << " " << sun_deg << " " << mu;
          }
        }
  // The sun straight along and opposite the view, and below the ground.
  for (double sun_deg : sun_elevations_deg()) {
    const glm::dvec3 sun = direction(sun_deg * kDeg, 0.0);
    for (const glm::dvec3& view : {sun, -sun}) {
      const glm::dvec3 value = sky_radiance(p, 1.7, view, sun);
      for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(value[c]) && value[c] >= 0.0);
    }
  }
  EXPECT_GT(calls, 1000);
}

TEST(AtmosphereSky, ConvergedUnderDoublingTheQuadrature) {
  // The accuracy target: doubling every quadrature (view ray and each sun
  // ray) changes the result by < 1e-5 relative.
  const AtmosphereParams p;
  double worst = 0.0;
  for (double h : camera_altitudes())
    for (double sun_deg : {-5.0, -0.5, -0.27, 0.0, 0.1, 0.27, 2.0, 30.0, 90.0})
      for (double mu : view_mus(p, h))
        for (double azimuth : {0.0, 2.0, std::numbers::pi}) {
          const glm::dvec3 view = direction_from_mu(mu, azimuth);
          const glm::dvec3 sun = direction(sun_deg * kDeg, 0.0);
          const glm::dvec3 a = sky_radiance(p, h, view, sun),
                           b = sky_radiance(p, h, view, sun, {2});
          for (int c = 0; c < 3; ++c) {
            if (b[c] < 1e-30) {  // fully in shadow or into the ground: both nothing
              EXPECT_LT(a[c], 1e-30);
              continue;
            }
            worst = std::max(worst, relative_error(a[c], b[c]));
            EXPECT_LT(relative_error(a[c], b[c]), 1e-5)
                << "h " << h << " sun " << sun_deg << " mu " << mu << " azimuth " << azimuth;
          }
        }
  RecordProperty("worst_relative_change", sci(worst));
  std::cout << "[ measured ] worst relative change on doubling the quadrature: " << worst << "\n";
}

TEST(AtmosphereSky, SymmetricInAzimuthAboutTheSunsVerticalPlane) {
  const AtmosphereParams p;
  const double sun_azimuth = 0.7;
  bool varies_with_azimuth = false;
  for (double h : {1.7, 5000.0})
    for (double sun_deg : {-1.0, 3.0, 40.0}) {
      const glm::dvec3 sun = direction(sun_deg * kDeg, sun_azimuth);
      for (double mu : {-0.3, 0.0, 0.02, 0.4})
        for (double delta : {0.3, 1.5, 2.9}) {
          const glm::dvec3 left =
              sky_radiance(p, h, direction_from_mu(mu, sun_azimuth - delta), sun);
          const glm::dvec3 right =
              sky_radiance(p, h, direction_from_mu(mu, sun_azimuth + delta), sun);
          const glm::dvec3 other =
              sky_radiance(p, h, direction_from_mu(mu, sun_azimuth + 0.5 * delta), sun);
          for (int c = 0; c < 3; ++c) {
            if (right[c] == 0.0) {
              EXPECT_EQ(left[c], 0.0);
              continue;
            }
            EXPECT_LT(relative_error(left[c], right[c]), 1e-12) << h << " " << sun_deg << " " << mu;
            varies_with_azimuth |= relative_error(other[c], right[c]) > 1e-3;
          }
        }
    }
  EXPECT_TRUE(varies_with_azimuth);  // so the symmetry above is not vacuous
}

TEST(AtmosphereSky, ComponentsTimesPhasesGiveTheRadiance) {
  // What the GPU does: store the components per direction, apply the phases
  // per pixel. The components do not depend on the phase function's g.
  AtmosphereParams p;
  const glm::dvec3 view = direction(4.0 * kDeg, 2.2), sun = direction(6.0 * kDeg, 0.0);
  const double nu = glm::dot(view, sun);
  const SkyRadianceComponents components = sky_radiance_components(p, 1.7, view, sun);
  const glm::dvec3 expected = rayleigh_phase(nu) * components.rayleigh +
                              cornette_shanks_phase(nu, p.mie_g) * components.mie;
  const glm::dvec3 value = sky_radiance(p, 1.7, view, sun);
  for (int c = 0; c < 3; ++c) EXPECT_LT(relative_error(value[c], expected[c]), 1e-14);
  p.mie_g = 0.5;
  const SkyRadianceComponents other_g = sky_radiance_components(p, 1.7, view, sun);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(other_g.mie[c], components.mie[c]);
  // Rayleigh scattering is bluer than Mie (k_r goes as lambda^-4).
  EXPECT_GT(components.rayleigh.z / components.rayleigh.x, components.mie.z / components.mie.x);
}

TEST(AtmosphereSky, InscatteringGrowsWithDistanceToTheSkyValue) {
  const AtmosphereParams p;
  const glm::dvec3 view = direction(1.0 * kDeg, 2.0), sun = direction(5.0 * kDeg, 0.0);
  double previous = 0.0;
  for (double distance : {100.0, 1e3, 1e4, 1e5, 1e6}) {
    const double value = inscattering_components(p, 1.7, view, sun, distance).rayleigh.z;
    EXPECT_GT(value, previous) << distance;
    previous = value;
  }
  const SkyRadianceComponents far = inscattering_components(p, 1.7, view, sun, 1e7);
  const SkyRadianceComponents sky = sky_radiance_components(p, 1.7, view, sun);
  EXPECT_EQ(far.rayleigh, sky.rayleigh);
  EXPECT_EQ(far.mie, sky.mie);
}

TEST(AtmosphereSky, FastEnoughToCallHundredsOfTimes) {
  const AtmosphereParams p;
  int calls = 0;
  double sink = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (double h : {1.7, 1000.0})
    for (double sun_deg : {-2.0, 0.2, 10.0, 60.0})
      for (double mu : {-0.2, -0.0002, 0.0, 0.01, 0.1, 0.5, 0.9})
        for (double azimuth : {0.0, 1.0, 2.0, 3.0}) {
          sink +=
              sky_radiance(p, h, direction_from_mu(mu, azimuth), direction(sun_deg * kDeg, 0.0)).z;
          ++calls;
        }
  const double ms_per_call =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
      calls;
  RecordProperty("ms_per_call", sci(ms_per_call));
  std::cout << "[ measured ] sky_radiance: " << ms_per_call << " ms per call over " << calls
            << " calls\n";
  EXPECT_GT(sink, 0.0);
  EXPECT_LT(ms_per_call, 10.0);
}

}  // namespace
}  // namespace shafts
