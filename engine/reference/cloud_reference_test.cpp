// The CPU cloud reference (engine/reference/cloud_reference.h) against closed forms in
// a homogeneous box, and its own convergence. The GPU slices are tested
// against it in tests/clouds_test.cpp.
#include "engine/reference/cloud_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/core/numerics.h"

namespace shafts {
namespace {

// No air: g_sun is the visible fraction of the disk (1 for a high sun),
// g_view = 1, no haze.
AtmosphereParams vacuum() {
  AtmosphereParams a;
  a.rayleigh_scattering = glm::dvec3(0.0);
  a.mie_scattering = a.mie_extinction = 0.0;
  a.sun_irradiance = {1.0, 0.9, 0.8};
  return a;
}

// A box [x0, x0 + L] x [y0, y0 + H] x [z0, z0 + W] of constant extinction.
CloudMedium homogeneous_box(glm::dvec3 lo, glm::dvec3 size, double sigma, double step) {
  CloudMedium m;
  m.unit_cube_to_world = glm::dmat4(1.0);
  for (int k = 0; k < 3; ++k) m.unit_cube_to_world[k][k] = size[k];
  m.unit_cube_to_world[3] = glm::dvec4(lo, 1.0);
  m.density = [sigma](const glm::dvec3&) { return sigma; };
  m.step = step;
  return m;
}

constexpr double kPi = std::numbers::pi;

TEST(CloudReference, HorizontalRayWithTheSunOverheadMatchesTheClosedForm) {
  // Along a horizontal ray every point is the same depth below the top, so
  // G = exp(-sigma (top - y)) is constant and the integral is closed:
  //   L = I_s (F(90 deg) G + a / 4 pi) (1 - exp(-sigma L)),  T = exp(-sigma L).
  const double sigma = 0.004, L = 800, top = 1600, y = 1350;
  CloudMedium m = homogeneous_box({0, 1000, 0}, {L, top - 1000, 500}, sigma, 7.0);
  CloudLight light;
  light.atmosphere = vacuum();
  light.sun_direction = {0, 1, 0};
  light.ambient = 0.7;
  CloudRay r = cloud_reference_ray(m, light, {-300, y, 250}, {1, 0, 0});
  ASSERT_TRUE(r.hits_box);
  const double G = std::exp(-sigma * (top - y));
  const double F = cornette_shanks_phase(0.0, light.atmosphere.mie_g);
  const double opacity = -std::expm1(-sigma * L);
  EXPECT_NEAR(r.transmittance, std::exp(-sigma * L), 1e-12);
  for (int c = 0; c < 3; ++c) {
    const double expected =
        light.atmosphere.sun_irradiance[c] * (F * G + 0.7 / (4 * kPi)) * opacity;
    EXPECT_NEAR(r.radiance[c], expected, 1e-9 * expected) << "channel " << c;
  }
}

TEST(CloudReference, RisingRayConvergesToTheClosedFormAtSecondOrder) {
  // A ray rising at beta through the box's left and right faces, the sun
  // overhead: G(s) = exp(-sigma (top - y_e - s sin beta)), so
  //   L_sun = I_s F sigma e^{-sigma (top - y_e)} (1 - e^{-sigma P (1 - sin beta)})
  //           / (sigma (1 - sin beta)),  P = L / cos beta.
  const double sigma = 0.003, L = 1000, top = 2000, beta = 0.2;
  const glm::dvec3 dir(std::cos(beta), std::sin(beta), 0.0);
  const glm::dvec3 camera(-500, 1200, 300);
  const double y_e = camera.y + 500 * std::tan(beta);
  const double P = L / std::cos(beta);
  const double F = cornette_shanks_phase(dir.y, 0.8);
  const double k = sigma * (1 - std::sin(beta));
  const double expected = F * sigma * std::exp(-sigma * (top - y_e)) * -std::expm1(-k * P) / k;
  CloudLight light;
  light.atmosphere = vacuum();
  light.atmosphere.sun_irradiance = glm::dvec3(1.0);
  light.sun_direction = {0, 1, 0};
  light.ambient = 0.0;
  double previous_error = 0;
  for (double step : {40.0, 20.0, 10.0}) {
    CloudMedium m = homogeneous_box({0, 1000, 0}, {L, top - 1000, 600}, sigma, step);
    CloudRay r = cloud_reference_ray(m, light, camera, dir);
    const double error = std::abs(r.radiance.x - expected) / expected;
    EXPECT_NEAR(r.transmittance, std::exp(-sigma * P), 1e-12);
    if (previous_error > 0) {
      // Midpoint rule: halving the step quarters the error (3.5-4.5x here).
      EXPECT_GT(previous_error / error, 3.5) << "step " << step;
      EXPECT_LT(previous_error / error, 4.5) << "step " << step;
    }
    previous_error = error;
  }
  EXPECT_LT(previous_error, 1e-4);
}

TEST(CloudReference, TransmittanceToTheSunIsTheSlantPathThroughTheBox) {
  const double sigma = 0.002;
  CloudMedium m = homogeneous_box({0, 1000, 0}, {1000, 500, 1000}, sigma, 5.0);
  const glm::dvec3 sun = glm::normalize(glm::dvec3(0.6, 0.8, 0.0));
  // From (500, 1100, 500) toward the sun: out of the top (y = 1500) after
  // 400 / 0.8 = 500 m, at x = 800, inside the box's x range.
  EXPECT_NEAR(cloud_reference_transmittance_to_sun(m, {500, 1100, 500}, sun),
              std::exp(-sigma * 500.0), 1e-12);
  // Below the box: the same path through it plus the air gap.
  EXPECT_NEAR(cloud_reference_transmittance_to_sun(m, {200, 700, 500}, sun),
              std::exp(-sigma * 500.0 / 0.8), 1e-12);
  // Beside its shadow: nothing in the way.
  EXPECT_EQ(cloud_reference_transmittance_to_sun(m, {-900, 900, 500}, sun), 1.0);
}

// The sunlight reaching a ground point: I_s g_sun G, with G the slant path
// through the slab above it and g_sun the reference atmosphere's (here: the
// vacuum's 1 for a high sun, and the Earth's against sun_transmittance).
TEST(CloudReference, SunlightAtAGroundPointIsTheSunDimmedByTheCloudAbove) {
  const double sigma = 0.002;
  CloudMedium m = homogeneous_box({-2000, 1000, -2000}, {4000, 500, 4000}, sigma, 5.0);
  CloudLight light;
  light.atmosphere = vacuum();
  light.sun_direction = glm::normalize(glm::dvec3(0.6, 0.8, 0.0));
  const glm::dvec3 under = cloud_reference_sunlight_at(m, light, {0, 0, 0});
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(under[c], light.atmosphere.sun_irradiance[c] * std::exp(-sigma * 500.0 / 0.8),
                1e-12);
  // Beside the cloud's shadow the ground gets the whole sun.
  EXPECT_EQ(cloud_reference_sunlight_at(m, light, {-5000, 0, 0}), light.atmosphere.sun_irradiance);
  // Through air the sun is dimmed by g_sun as well, G unchanged.
  light.atmosphere = AtmosphereParams{};
  const glm::dvec3 g_sun = sun_transmittance(light.atmosphere, 0.0, 0.8);
  const glm::dvec3 air = cloud_reference_sunlight_at(m, light, {0, 0, 0});
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(air[c], light.atmosphere.sun_irradiance[c] * g_sun[c] * std::exp(-sigma * 625.0),
                1e-12 * light.atmosphere.sun_irradiance[c]);
}

TEST(CloudReference, ZeroDensityAddsNothingEvenThroughAir) {
  CloudMedium m = homogeneous_box({-500, 2000, -3000}, {1000, 500, 1000}, 0.0, 10.0);
  CloudLight light;
  light.sun_direction = glm::normalize(glm::dvec3(0.3, 0.5, -0.8));
  CloudRay r = cloud_reference_ray(m, light, {0, 300, 0}, glm::normalize(glm::dvec3(0, 0.7, -1)));
  EXPECT_TRUE(r.hits_box);
  EXPECT_EQ(r.transmittance, 1.0);
  EXPECT_EQ(r.radiance, glm::dvec3(0.0));
}

TEST(CloudReference, AnOpaqueShadowedCloudShowsTheHazeInFrontOfIt) {
  // Opaque, ambient 0 and lit from behind through 1 km of cloud: all the eye
  // gets is the air between it and the cloud's face, which the reference
  // atmosphere integrates on its own.
  AtmosphereParams air;
  const glm::dvec3 camera(0, 500, 0);
  const glm::dvec3 dir = glm::normalize(glm::dvec3(0, 0.1, -1));
  CloudMedium m = homogeneous_box({-1000, 0, -9000}, {2000, 3000, 1000}, 0.5, 1.0);
  double t0, t1;
  ASSERT_TRUE(cloud_box_interval(m.unit_cube_to_world, camera, dir, t0, t1));
  EXPECT_NEAR(t0, 8000.0 / (1.0 / std::sqrt(1.01)), 1e-6);
  CloudLight light;
  light.atmosphere = air;
  light.sun_direction = glm::normalize(glm::dvec3(0, 0.3, -1));
  light.ambient = 0.0;
  CloudRay r = cloud_reference_ray(m, light, camera, dir);
  EXPECT_LT(r.transmittance, 1e-200);
  const glm::dvec3 haze =
      apply_phase_functions(air, inscattering_components(air, 500.0, dir, light.sun_direction, t0),
                            glm::dot(dir, light.sun_direction));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(r.radiance[c], haze[c], 5e-4 * haze[c]) << c;
}

TEST(CloudReference, VolumeRaysConvergeWithTheStep) {
  // A 12^3 blob with air: halving the step changes the result by < 0.1%.
  CloudVolume v;
  v.dims = {12, 12, 12};
  v.density.resize(v.voxel_count());
  for (uint32_t z = 0; z < 12; ++z)
    for (uint32_t y = 0; y < 12; ++y)
      for (uint32_t x = 0; x < 12; ++x) {
        glm::dvec3 q = (glm::dvec3(x, y, z) + 0.5) / 12.0 - 0.5;
        v.density[(z * 12 + y) * 12 + x] = float(0.01 * std::max(0.0, 1 - 4 * glm::dot(q, q)));
      }
  v.unit_cube_to_world = glm::dmat4(1.0);
  for (int k = 0; k < 3; ++k) v.unit_cube_to_world[k][k] = 1200;
  v.unit_cube_to_world[3] = glm::dvec4(-600, 1500, -5000, 1);
  CloudLight light;
  light.sun_direction = glm::normalize(glm::dvec3(0.5, 0.6, 0.3));
  const glm::dvec3 camera(0, 300, 0);
  for (glm::dvec3 dir : {glm::dvec3(0, 0.42, -1), glm::dvec3(0.05, 0.36, -1)}) {
    dir = glm::normalize(dir);
    CloudRay coarse = cloud_reference_ray(cloud_medium(v, 4), light, camera, dir);
    CloudRay fine = cloud_reference_ray(cloud_medium(v, 8), light, camera, dir);
    ASSERT_TRUE(fine.hits_box);
    EXPECT_LT(fine.transmittance, 0.9);  // the ray does cross cloud
    EXPECT_NEAR(coarse.transmittance, fine.transmittance, 1e-3);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(coarse.radiance[c], fine.radiance[c], 1e-3 * fine.radiance[c]);
  }
}

}  // namespace
}  // namespace shafts
