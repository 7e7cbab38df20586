// The paper's sky (§4.1, eq. 1-6) on the GPU against the independent
// double-precision CPU integration (engine/core/atmosphere.cpp), the persistent
// dome (§3), and the output pass's tonemap against the CPU's.
#include <cmath>
#include <numbers>

#include "engine/core/atmosphere.h"
#include "engine/frame/renderer.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

using test::GpuTest;
constexpr double kDeg = std::numbers::pi / 180.0;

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

}  // namespace
}  // namespace shafts
