// The paper's sky (§4.1, eq. 1-6) on the GPU against the independent
// double-precision CPU integration (engine/core/atmosphere.cpp), the persistent
// dome (§3), the output pass's tonemap against the CPU's, and the sun's disc
// (passes/sky.h): unclamped where resolved, its flux the irradiance.
#include "passes/sky.h"

#include <cmath>
#include <numbers>

#include "engine/core/atmosphere.h"
#include "engine/frame/renderer.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

using test::GpuTest;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kPi = std::numbers::pi;

FrameSpec fisheye_spec(double sun_altitude_deg, uint32_t size) {
  FrameSpec s;
  s.width = s.height = size;
  s.projection = Projection::Fisheye;
  s.camera.position = {0, 1.7, 0};
  s.sun_direction = sun_direction(sun_altitude_deg * kDeg, 20.0 * kDeg);
  return s;
}

// The direction of pixel (x, y) of an equidistant fisheye (README conventions).
std::optional<glm::dvec3> fisheye_dir(uint32_t x, uint32_t y, uint32_t w, uint32_t h) {
  double u = 2.0 * (x + 0.5) / w - 1.0;
  double v = -(2.0 * (y + 0.5) / h - 1.0);
  double r = std::sqrt(u * u + v * v);
  if (r > 1.0) return std::nullopt;
  double theta = r * std::numbers::pi / 2;
  if (r == 0) return glm::dvec3(0, 1, 0);
  return glm::dvec3(std::sin(theta) * u / r, std::cos(theta), -std::sin(theta) * v / r);
}

struct SkyErrors {
  double max_rel = 0;
  int samples = 0;
  std::string worst;
};

SkyErrors compare_sky(const RenderResult& res, const FrameSpec& s, uint32_t stride) {
  SkyErrors e;
  const AtmosphereParams& atmo = s.atmosphere;
  for (uint32_t y = stride / 2; y < s.height; y += stride)
    for (uint32_t x = stride / 2; x < s.width; x += stride) {
      auto dir = fisheye_dir(x, y, s.width, s.height);
      if (!dir) continue;
      // The reference is the sky without the sun's disc (tested below).
      if (glm::dot(*dir, glm::normalize(s.sun_direction)) > std::cos(3.0 * kPi / s.width)) continue;
      glm::dvec3 ref = sky_radiance(atmo, s.camera.position.y, *dir, s.sun_direction);
      const float* px = &res.hdr.rgba[(size_t(y) * s.width + x) * 4];
      for (int c = 0; c < 3; ++c) {
        double rel = std::abs(px[c] - ref[c]) / std::max(ref[c], 1e-30);
        if (rel > e.max_rel) {
          e.max_rel = rel;
          e.worst = "pixel (" + std::to_string(x) + "," + std::to_string(y) + ") channel " +
                    std::to_string(c) + " gpu " + std::to_string(px[c]) + " cpu " +
                    std::to_string(ref[c]) + " elevation " +
                    std::to_string(std::asin(dir->y) / kDeg) + " deg";
        }
      }
      ++e.samples;
    }
  return e;
}

class SkyAccuracy : public GpuTest,
                    public ::testing::WithParamInterface<std::pair<double, double>> {};

TEST_P(SkyAccuracy, MatchesTheDoublePrecisionCpuIntegral) {
  auto [sun_altitude, tolerance] = GetParam();
  Renderer r(validated());
  FrameSpec s = fisheye_spec(sun_altitude, 96);
  RenderResult res = r.render(s);
  SkyErrors e = compare_sky(res, s, 4);
  EXPECT_GT(e.samples, 300);
  EXPECT_LE(e.max_rel, tolerance) << "worst: " << e.worst;
  RecordProperty("max_relative_error", std::to_string(e.max_rel));
  std::cout << "sun altitude " << sun_altitude << " deg: max relative error " << e.max_rel
            << " over " << e.samples << " directions (worst " << e.worst << ")\n";
}

INSTANTIATE_TEST_SUITE_P(SunAltitudes, SkyAccuracy,
                         ::testing::Values(std::pair{80.0, 1e-2}, std::pair{30.0, 1e-2},
                                           std::pair{9.0, 1e-2}, std::pair{1.0, 3e-2}));

TEST_F(GpuTest, SkyIsFiniteAndNonNegativeWithTheSunAtAndBelowTheHorizon) {
  Renderer r(validated());
  for (double alt : {0.0, -0.5, -5.0}) {
    FrameSpec s = fisheye_spec(alt, 48);
    RenderResult res = r.render(s);
    for (float v : res.hdr.rgba) {
      ASSERT_TRUE(std::isfinite(v)) << "sun altitude " << alt;
      ASSERT_GE(v, 0.f) << "sun altitude " << alt;
    }
  }
}

TEST_F(GpuTest, DomeIsKeptUntilSunAltitudeOrViewHeightChange) {
  Renderer r(validated());
  FrameSpec s = fisheye_spec(30, 32);
  RenderResult first = r.render(s);
  EXPECT_NE(first.graph_text.find("sky_integrate"), std::string::npos);
  EXPECT_NE(first.graph_text.find("1. gsun"), std::string::npos);

  RenderResult again = r.render(s);
  EXPECT_EQ(again.graph_text.find("sky_integrate"), std::string::npos) << again.graph_text;
  EXPECT_EQ(again.graph_text.find("gsun (compute)"), std::string::npos) << again.graph_text;
  EXPECT_EQ(again.hdr.rgba, first.hdr.rgba);

  // Another sun azimuth and camera orientation reuse the dome (it is indexed
  // relative to the sun)...
  FrameSpec turned = s;
  turned.sun_direction = sun_direction(30 * kDeg, 140 * kDeg);
  turned.projection = Projection::Perspective;
  turned.camera = camera_looking_at({0, 1.7, 0}, {1, 1.7, 0.3}, 50 * kDeg);
  RenderResult reused = r.render(turned);
  EXPECT_EQ(reused.graph_text.find("sky_integrate"), std::string::npos);
  // ...and give what a fresh renderer computes from scratch.
  Renderer fresh(validated());
  RenderResult scratch = fresh.render(turned);
  ASSERT_EQ(reused.hdr.rgba.size(), scratch.hdr.rgba.size());
  for (size_t i = 0; i < scratch.hdr.rgba.size(); ++i)
    ASSERT_NEAR(reused.hdr.rgba[i], scratch.hdr.rgba[i],
                1e-3 * std::abs(scratch.hdr.rgba[i]) + 1e-7);

  FrameSpec lower_sun = s;
  lower_sun.sun_direction = sun_direction(10 * kDeg, 20 * kDeg);
  EXPECT_NE(r.render(lower_sun).graph_text.find("sky_integrate"), std::string::npos);
  FrameSpec higher_camera = lower_sun;
  higher_camera.camera.position.y = 500;
  EXPECT_NE(r.render(higher_camera).graph_text.find("sky_integrate"), std::string::npos);
}

TEST_F(GpuTest, OutputPassTonemapsLikeTheCpuPngWriter) {
  Renderer r(validated());
  FrameSpec s = fisheye_spec(9, 64);
  s.exposure = 20;
  RenderResult res = r.render(s);
  int worst = 0;
  for (size_t p = 0; p < size_t(s.width) * s.height; ++p) {
    const float* h = &res.hdr.rgba[p * 4];
    auto cpu = tonemap_to_srgb8(h[0], h[1], h[2], float(s.exposure));
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, std::abs(int(cpu[c]) - int(res.ldr.rgba[p * 4 + c])));
    ASSERT_EQ(res.ldr.rgba[p * 4 + 3], 255);
  }
  // Vulkan does not require correctly rounded pow/division: one code of slack.
  EXPECT_LE(worst, 1);
}

TEST_F(GpuTest, PerspectiveViewAgreesWithTheCpuBelowAndAboveTheHorizon) {
  Renderer r(validated());
  FrameSpec s;
  s.width = 64;
  s.height = 48;
  s.camera.position = {0, 1.7, 0};
  s.camera.yfov = 60 * kDeg;
  s.sun_direction = sun_direction(9 * kDeg, -30 * kDeg);
  RenderResult res = r.render(s);
  gpu::FrameUniforms u = make_uniforms(s);
  glm::dmat4 inv(u.inv_view_proj);
  double worst = 0;
  std::string where;
  for (uint32_t y = 2; y < s.height; y += 5)
    for (uint32_t x = 2; x < s.width; x += 5) {
      glm::dvec4 p = inv * glm::dvec4(2.0 * (x + 0.5) / s.width - 1.0,
                                      2.0 * (y + 0.5) / s.height - 1.0, 0.5, 1.0);
      glm::dvec3 dir = glm::normalize(glm::dvec3(p) / p.w);
      if (glm::dot(dir, glm::normalize(s.sun_direction)) > std::cos(3.0 * kDeg)) continue;  // disc
      glm::dvec3 ref = sky_radiance(s.atmosphere, 1.7, dir, s.sun_direction);
      const float* px = &res.hdr.rgba[(size_t(y) * s.width + x) * 4];
      for (int c = 0; c < 3; ++c) {
        double rel = std::abs(px[c] - ref[c]) / ref[c];
        if (rel > worst) {
          worst = rel;
          where = "pixel (" + std::to_string(x) + "," + std::to_string(y) + ") elevation " +
                  std::to_string(std::asin(dir.y) / kDeg) + " deg, gpu " + std::to_string(px[c]) +
                  " cpu " + std::to_string(ref[c]);
        }
      }
    }
  EXPECT_LE(worst, 1e-2) << where;
}

// The sun's disc (passes/sky.h), seen through no air so that its pixels are
// the disc alone, at an exposure that shows its radiance (1e-3: the
// pre-exposure then stores all of it): where pixels resolve it (a 2-degree
// view, 0.02 degrees a pixel) those wholly inside hold I_s / Omega as it is,
// finite and not clamped, and at any resolution the image's flux, sum of
// radiance x pixel solid angle, is the irradiance: the coverage box-filters
// the disc over each pixel.
double perspective_pixel_solid_angle(const FrameSpec& s, uint32_t x, uint32_t y) {
  const double d = 2.0 * std::tan(0.5 * s.camera.yfov) / s.height;
  const double u = (x + 0.5 - 0.5 * s.width) * d, v = (y + 0.5 - 0.5 * s.height) * d;
  return d * d / std::pow(1.0 + u * u + v * v, 1.5);
}

FrameSpec vacuum_sun_view(double fov_deg, uint32_t size) {
  FrameSpec s;
  s.width = s.height = size;
  s.atmosphere.rayleigh_scattering = glm::dvec3(0.0);
  s.atmosphere.mie_scattering = s.atmosphere.mie_extinction = 0.0;
  s.atmosphere.sun_irradiance = {1.0, 0.9, 0.8};
  s.sun_direction = sun_direction(25 * kDeg, 10 * kDeg);
  s.exposure = 1e-3;
  // The camera's axis a little off the sun, so the disc is not centred on
  // a pixel corner.
  const glm::dvec3 aim = glm::normalize(s.sun_direction + glm::dvec3(0.0013, -0.0007, 0.0004));
  s.camera = camera_looking_at({0, 100, 0}, glm::dvec3(0, 100, 0) + aim, fov_deg * kDeg);
  return s;
}

TEST_F(GpuTest, SunDiscIsStoredUnclampedAndItsFluxIsTheIrradiance) {
  Renderer r(validated());
  for (auto [fov, size] : {std::pair{2.0, 96u}, std::pair{20.0, 64u}, std::pair{60.0, 48u}}) {
    const FrameSpec s = vacuum_sun_view(fov, size);
    const RenderResult res = r.render(s);
    const glm::dvec3 disc = sun_disc_radiance(s.atmosphere);
    const glm::dvec3 sun = glm::normalize(s.sun_direction);
    const glm::dmat4 inv(make_uniforms(s).inv_view_proj);
    glm::dvec3 flux(0.0);
    int inside = 0, inside_wrong = 0;
    for (uint32_t y = 0; y < s.height; ++y)
      for (uint32_t x = 0; x < s.width; ++x) {
        const float* px = &res.hdr.rgba[(size_t(y) * s.width + x) * 4];
        const double omega = perspective_pixel_solid_angle(s, x, y);
        glm::dvec4 q = inv * glm::dvec4(2.0 * (x + 0.5) / s.width - 1.0,
                                        2.0 * (y + 0.5) / s.height - 1.0, 0.5, 1.0);
        const glm::dvec3 dir = glm::normalize(glm::dvec3(q) / q.w);
        // Wholly inside: the pixel's centre deeper than its diagonal.
        const bool whole = std::acos(std::min(1.0, glm::dot(dir, sun))) <
                           s.atmosphere.sun_angular_radius - 2.0 * std::sqrt(omega);
        for (int c = 0; c < 3; ++c) {
          ASSERT_TRUE(std::isfinite(px[c])) << "fov " << fov;
          flux[c] += px[c] * omega;
        }
        if (whole) {
          ++inside;
          for (int c = 0; c < 3; ++c)
            if (std::abs(px[c] - disc[c]) > 2e-3 * disc[c]) ++inside_wrong;
        }
      }
    std::cout << "sun disc, fov " << fov << " deg at " << size << "^2: flux " << flux.x << ", "
              << flux.y << ", " << flux.z << " (irradiance 1, 0.9, 0.8); " << inside
              << " pixels wholly inside the disc\n";
    if (fov == 2.0) {
      EXPECT_GT(inside, 100);
    }
    EXPECT_EQ(inside_wrong, 0) << "fov " << fov;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(flux[c], s.atmosphere.sun_irradiance[c], 0.01 * s.atmosphere.sun_irradiance[c])
          << "fov " << fov << " channel " << c;
  }
}

// At the default exposure (8) the pre-exposure is the sky's own, and the
// disc is stored up to where the tonemap is white (64 / exposure): its pixels
// are finite, at least that bright, and white in the PNG, as the unclamped
// disc would be.
TEST_F(GpuTest, SunDiscAtTheDefaultExposureIsFiniteAndWhite) {
  Renderer r(validated());
  FrameSpec s = vacuum_sun_view(2.0, 64);
  s.exposure = 8;
  FrameSpec no_disc = s;
  no_disc.sun_disc = false;
  ASSERT_EQ(pre_exposure(s), pre_exposure(no_disc));
  const RenderResult res = r.render(s);
  const size_t centre = (size_t(s.height / 2) * s.width + s.width / 2) * 4;
  for (int c = 0; c < 3; ++c) {
    ASSERT_TRUE(std::isfinite(res.hdr.rgba[centre + c]));
    EXPECT_GE(res.hdr.rgba[centre + c], 64.0 / s.exposure);
    EXPECT_EQ(res.ldr.rgba[centre + c], 255);
  }
  EXPECT_EQ(r.render(no_disc).hdr.rgba[centre], 0.f);  // no air: nothing but the disc
}

// Through the Earth's air the disc is dimmed by the transmittance along the
// sun's ray (g_sun of the camera, without the disk's visible fraction) and
// stays finite at a low sun.
TEST_F(GpuTest, SunDiscIsAttenuatedByTheTransmittanceTowardTheSun) {
  Renderer r(validated());
  for (double elevation : {30.0, 5.0}) {
    FrameSpec s = vacuum_sun_view(2.0, 64);
    s.atmosphere = AtmosphereParams{};
    s.sun_direction = sun_direction(elevation * kDeg, 10 * kDeg);
    s.camera = camera_looking_at({0, 100, 0}, glm::dvec3(0, 100, 0) + s.sun_direction, 2.0 * kDeg);
    const RenderResult res = r.render(s);
    const glm::dvec3 expected =
        sun_disc_radiance(s.atmosphere) *
        glm::exp(-optical_depth_along_ray(s.atmosphere, 100.0, std::sin(elevation * kDeg),
                                          kInfiniteDistance));
    const size_t centre = (size_t(s.height / 2) * s.width + s.width / 2) * 4;
    for (int c = 0; c < 3; ++c) {
      const double got = res.hdr.rgba[centre + c];
      ASSERT_TRUE(std::isfinite(got));
      // The sky in front of the disc adds its in-scattering (< 1e-3 of it).
      EXPECT_NEAR(got, expected[c], 0.01 * expected[c]) << "sun " << elevation << " channel " << c;
    }
  }
}

}  // namespace
}  // namespace shafts
