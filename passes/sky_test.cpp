// The sun's disc (passes/sky.h) on the CPU: its radiance integrated over its
// solid angle is the solar irradiance, and the pre-exposure stores it inside
// fp16 as far as the tonemap can show it.
#include "passes/sky.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "engine/frame/frame.h"
#include "glsl/shared_types.h"

namespace shafts {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// int_cap L dOmega = int_0^r L 2 pi sin(theta) dtheta, by the midpoint rule.
TEST(SunDisc, RadianceIntegratedOverTheDiscIsTheIrradiance) {
  for (double radius : {0.004675, 0.001, 0.05, 0.3}) {
    AtmosphereParams a;
    a.sun_angular_radius = radius;
    a.sun_irradiance = {1.0, 0.9, 0.75};
    const glm::dvec3 L = sun_disc_radiance(a);
    const int n = 100000;
    double solid_angle = 0;
    for (int i = 0; i < n; ++i) {
      const double theta = (i + 0.5) * radius / n;
      solid_angle += 2.0 * kPi * std::sin(theta) * radius / n;
    }
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(L[c] * solid_angle, a.sun_irradiance[c], 1e-9 * a.sun_irradiance[c])
          << "radius " << radius;
  }
  AtmosphereParams none;
  none.sun_angular_radius = 0;
  EXPECT_EQ(sun_disc_radiance(none), glm::dvec3(0.0));
}

FrameSpec looking_at_the_sun(double fov_deg, uint32_t size) {
  FrameSpec s;
  s.width = s.height = size;
  s.sun_direction = sun_direction(20 * kDeg, 10 * kDeg);
  s.camera =
      camera_looking_at({0, 100, 0}, glm::dvec3(0, 100, 0) + s.sun_direction, fov_deg * kDeg);
  return s;
}

// The pre-exposure stores the disc's brightest pixel as it is up to where
// the tonemap is white (x = value * exposure = 64), at half of fp16's largest
// value: at the default exposure (8) the sky's own bound already does, and the
// pre-exposure is that of a frame without the disc; at an exposure low enough
// to show the disc's radiance it is lowered to hold the whole disc; a pixel
// larger than the disc holds at most the disc's flux over that pixel.
TEST(SunDisc, PreExposureStoresTheDiscAsFarAsTheTonemapCanShowIt) {
  FrameSpec narrow = looking_at_the_sun(2.0, 512);
  const double disc = sun_disc_radiance(narrow.atmosphere).x;
  EXPECT_NEAR(disc, 1.0 / (kPi * 0.004675 * 0.004675), 1e-3 * disc);
  EXPECT_EQ(sun_disc_pixel_peak(narrow), disc);
  FrameSpec no_disc = narrow;
  no_disc.sun_disc = false;
  EXPECT_EQ(sun_disc_pixel_peak(no_disc), 0.0);
  ASSERT_EQ(narrow.exposure, 8.0);
  EXPECT_EQ(pre_exposure(narrow), pre_exposure(no_disc));
  EXPECT_GE(SHAFTS_SUN_DISC_STORED_MAX / pre_exposure(narrow), 64.0 / narrow.exposure);

  narrow.exposure = 1e-3;  // x = 14.6 at the disc: not white
  EXPECT_NEAR(pre_exposure(narrow) * disc, SHAFTS_SUN_DISC_STORED_MAX, 1e-6);
  EXPECT_LT(pre_exposure(narrow), pre_exposure(no_disc) / 50);

  FrameSpec wide = looking_at_the_sun(60.0, 64);  // pixels ~1 degree: the disc in one
  wide.exposure = 1e-3;
  EXPECT_LT(sun_disc_pixel_peak(wide), disc);
  EXPECT_NEAR(pre_exposure(wide) * sun_disc_pixel_peak(wide), SHAFTS_SUN_DISC_STORED_MAX, 1e-6);

  FrameSpec away = narrow;
  away.camera =
      camera_looking_at({0, 100, 0}, glm::dvec3(0, 100, 0) - away.sun_direction, 60.0 * kDeg);
  EXPECT_EQ(sun_disc_pixel_peak(away), 0.0);
  no_disc.exposure = away.exposure;
  EXPECT_EQ(pre_exposure(away), pre_exposure(no_disc));

  FrameSpec fisheye = narrow;
  fisheye.projection = Projection::Fisheye;
  fisheye.width = fisheye.height = 96;
  EXPECT_GT(sun_disc_pixel_peak(fisheye), 0.0);
  EXPECT_LE(pre_exposure(fisheye) * sun_disc_pixel_peak(fisheye),
            SHAFTS_SUN_DISC_STORED_MAX * (1 + 1e-12));
}

}  // namespace
}  // namespace shafts
