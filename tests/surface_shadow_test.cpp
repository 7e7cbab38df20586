// Surface shadows (paper Fig. 1 step 3) against geometry whose answer is known
// exactly: a flat lit plane, which must not shadow itself at any sun
// elevation (shadow acne), and a thin wall on that plane, whose shadow must
// reach its foot (no peter-panning) and stop where the geometry says.
//
// The visibility V of a pixel is read as (on - medium) / (off - medium): the
// frame with surface shadows, the frame without, and the frame with albedo 0
// (the aerial perspective alone, identical in all three), so the atmosphere's
// in-scattering cancels and V is the surface term's ratio.
#include <cmath>
#include <numbers>

#include "engine/frame/renderer.h"
#include "engine/reference/cloud_reference.h"
#include "engine/reference/shaft_reference.h"
#include "tests/cloud_scenes.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

using test::GpuTest;
constexpr double kDeg = std::numbers::pi / 180.0;

// The per-pixel visibility of the sun on the surface (NaN where the surface
// term is too small to read in fp16).
std::vector<double> surface_visibility(Renderer& r, FrameSpec s) {
  s.shaft_method = ShaftMethod::None;
  s.terrain_ambient = 0;  // the lit term alone
  s.surface_shadows = true;
  const RenderResult on = r.render(s);
  s.surface_shadows = false;
  const RenderResult off = r.render(s);
  s.terrain_albedo = 0;
  const RenderResult medium = r.render(s);
  std::vector<double> v(size_t(s.width) * s.height, std::nan(""));
  for (size_t i = 0; i < v.size(); ++i) {
    double a = 0, b = 0;
    for (int c = 0; c < 3; ++c) {
      a += on.hdr.rgba[i * 4 + c] - medium.hdr.rgba[i * 4 + c];
      b += off.hdr.rgba[i * 4 + c] - medium.hdr.rgba[i * 4 + c];
    }
    const double total = off.hdr.rgba[i * 4] + off.hdr.rgba[i * 4 + 1] + off.hdr.rgba[i * 4 + 2];
    if (b > 0.05 * total) v[i] = a / b;  // the surface is at least 5% of the pixel
  }
  return v;
}

// The wall scene's homogeneous atmosphere and camera over a flat grid of
// 17 x 17 vertices, 20 km square, at y = 0 (no occluder at all).
Scene flat_plane_scene(double sun_elevation_deg, double sun_azimuth_deg = 30.0) {
  WallSceneParams w;
  w.sun_altitude_deg = sun_elevation_deg;
  w.sun_azimuth_deg = sun_azimuth_deg;  // 30: off the grid's axes
  Scene s = make_wall_scene(w);
  Heightmap hm;
  hm.nx = hm.nz = 17;
  hm.origin = glm::dvec2(-10000.0);
  hm.spacing = glm::dvec2(1250.0);
  hm.heights.assign(size_t(hm.nx) * hm.nz, 0.0f);
  s.terrain->mesh = grid_mesh(hm);
  s.terrain->heightmap = hm;
  return s;
}

class FlatPlane : public GpuTest, public ::testing::WithParamInterface<double> {};

// Without an occluder every lit pixel has V = 1: the plane must not shadow
// itself (acne: the PCF taps around the lookup compared at the lookup's depth
// put the receiver behind itself at a grazing sun; 9 degrees lost ~4.5%).
TEST_P(FlatPlane, RendersTheSameWithAndWithoutSurfaceShadows) {
  const double elevation = GetParam();
  FrameSpec s = spec_from_scene(std::make_shared<const Scene>(flat_plane_scene(elevation)));
  s.width = 96;
  s.height = 64;
  Renderer r(validated());
  const std::vector<double> v = surface_visibility(r, s);
  int read = 0;
  double worst = 0, sum = 0;
  for (double x : v) {
    if (std::isnan(x)) continue;
    ++read;
    sum += x;
    worst = std::max(worst, std::abs(x - 1.0));
  }
  std::cout << "flat plane, sun " << elevation << " deg: mean V " << sum / std::max(read, 1)
            << ", worst |V - 1| " << worst << " over " << read << " pixels\n";
  ASSERT_GT(read, int(v.size()) / 2);
  EXPECT_LE(worst, 0.005);
}

INSTANTIATE_TEST_SUITE_P(SunElevations, FlatPlane, ::testing::Values(2.0, 9.0, 30.0));

// A thin wall (4 m thick, 30 m tall, under one shadow-map texel across) on
// the plane, seen from above: every ground pixel farther than one texel's
// ground footprint (texel / sin(elevation)) from the shadow's edges agrees
// with the exact ray test: in shadow from the wall's foot on (no
// peter-panning), lit beyond the shadow and on the sun side.
TEST_F(GpuTest, AThinWallShadowsTheGroundFromItsFootOn) {
  WallSceneParams w;
  w.wall = {{-300.0, 0.0, -1002.0}, {300.0, 30.0, -998.0}};
  w.sun_altitude_deg = 30.0;
  w.sun_azimuth_deg = 0.0;  // toward -Z: the shadow falls toward +Z
  FrameSpec s = spec_from_scene(std::make_shared<const Scene>(make_wall_scene(w)));
  s.camera = camera_looking_at({0.0, 250.0, -900.0}, {0.0, 0.0, -975.0}, 20.0 * kDeg);
  s.camera.znear = 1.0;
  s.width = s.height = 128;
  Renderer r(validated());
  const std::vector<double> v = surface_visibility(r, s);
  const double texel = std::abs(make_uniforms(s).shadow_texel);
  const double elevation = w.sun_altitude_deg * kDeg;
  const double footprint = texel / std::sin(elevation);
  const double back = w.wall.hi.z, length = w.wall.hi.y / std::tan(elevation);
  const glm::dvec3 sun = glm::normalize(s.sun_direction);
  const glm::dmat4 inv = glm::inverse(view_projection(s));
  int shadow_pixels = 0, lit_pixels = 0, wrong = 0;
  double gap = 0;
  std::string first_wrong;
  for (uint32_t y = 0; y < s.height; ++y)
    for (uint32_t x = 0; x < s.width; ++x) {
      const double vis = v[size_t(y) * s.width + x];
      if (std::isnan(vis)) continue;
      glm::dvec4 q = inv * glm::dvec4(2.0 * (x + 0.5) / s.width - 1.0,
                                      2.0 * (y + 0.5) / s.height - 1.0, 0.5, 1.0);
      const glm::dvec3 dir = glm::normalize(glm::dvec3(q) / q.w);
      auto t = wall_scene_hit(w, s.camera.position, dir);
      if (!t) continue;
      const glm::dvec3 p = s.camera.position + *t * dir;
      if (p.y > 1e-3) continue;                               // the wall itself
      if (std::abs(p.x) > w.wall.hi.x - footprint) continue;  // its ends
      const bool exact_lit = !ray_box_entry(w.wall, p + 0.01 * sun, sun).has_value();
      const double u = p.z - back;  // ground distance behind the wall
      // The gap between the wall's foot and where the shadow begins.
      if (u > 0 && u < 0.5 * length && vis > 0.5) gap = std::max(gap, u);
      bool expect_shadow = u > footprint && u < length - footprint;
      bool expect_lit = u > length + footprint || p.z < w.wall.lo.z - footprint;
      if (!expect_shadow && !expect_lit) continue;  // within a footprint of an edge
      EXPECT_EQ(expect_lit, exact_lit) << "the classification must follow the geometry";
      (expect_shadow ? shadow_pixels : lit_pixels)++;
      if ((vis > 0.5) != expect_lit) {
        if (!wrong++)
          first_wrong = "pixel (" + std::to_string(x) + "," + std::to_string(y) + ") " +
                        std::to_string(u) + " m behind the wall: V " + std::to_string(vis);
      }
    }
  std::cout << "thin wall: texel " << texel << " m, footprint " << footprint << " m; "
            << shadow_pixels << " shadowed and " << lit_pixels << " lit pixels compared, " << wrong
            << " wrong; lit up to " << gap << " m behind the wall\n";
  EXPECT_GT(shadow_pixels, 300);
  EXPECT_GT(lit_pixels, 300);
  EXPECT_EQ(wrong, 0) << first_wrong;
}

// Clouds shadow the ground: under the tests' three-lobed cloud (optical depth
// up to ~10) the terrain's sunlit radiance, read where nothing but the ground
// is in the pixel (no air: the pixel is albedo / pi * n.l * the sunlight),
// follows the CPU reference's sunlight at the ground point,
// I_s g_sun G (engine/reference/cloud_reference.h). The GPU's G comes from
// the attenuation buffer (128^2 sun rays over the box, 83 layers, fp16,
// bilinear across rays), the reference's from a march through the voxels.
TEST_F(GpuTest, CloudsShadowTheTerrainAsTheReferenceSaysTheSunReachesTheGround) {
  Scene scene = flat_plane_scene(55.0, 20.0);
  scene.clouds = test::blob_volume(1.0);
  scene.atmosphere.rayleigh_scattering = glm::dvec3(0.0);
  scene.atmosphere.mie_scattering = scene.atmosphere.mie_extinction = 0.0;
  FrameSpec s = spec_from_scene(std::make_shared<const Scene>(scene));
  ASSERT_TRUE(s.has_clouds());
  const glm::dvec3 sun = glm::normalize(s.sun_direction);
  // Looking down at the cloud's shadow from 400 m, far below the cloud's
  // base (1.4 km): no view ray meets the cloud.
  const glm::dvec3 centre(0.0, 2000.0, -5000.0);
  const glm::dvec3 shadow = centre - sun * (centre.y / sun.y);
  s.camera = camera_looking_at({shadow.x, 400.0, shadow.z + 2000.0}, shadow, 70.0 * kDeg);
  s.camera.znear = 1.0;
  s.width = 96;
  s.height = 72;
  s.shaft_method = ShaftMethod::None;
  s.surface_shadows = false;  // the flat ground shadows nothing; G alone
  s.terrain_ambient = 0;
  s.terrain_albedo = 1;
  Renderer r(validated());
  const RenderResult res = r.render(s);
  const CloudMedium medium = cloud_medium(*scene.clouds, 4.0);
  CloudLight light;
  light.atmosphere = s.atmosphere;
  light.sun_direction = sun;
  const glm::dmat4 inv = glm::inverse(view_projection(s));
  double sum2 = 0, worst = 0, deepest = 1;
  int under = 0, beside = 0, beside_wrong = 0;
  std::string where;
  for (uint32_t y = 0; y < s.height; ++y)
    for (uint32_t x = 0; x < s.width; ++x) {
      glm::dvec4 q = inv * glm::dvec4(2.0 * (x + 0.5) / s.width - 1.0,
                                      2.0 * (y + 0.5) / s.height - 1.0, 0.5, 1.0);
      const glm::dvec3 dir = glm::normalize(glm::dvec3(q) / q.w);
      if (!(dir.y < -0.05)) continue;
      const glm::dvec3 p = s.camera.position - dir * (s.camera.position.y / dir.y);
      if (std::abs(p.x) > 9000.0 || std::abs(p.z) > 9000.0) continue;  // off the plane
      const glm::dvec3 sunlight = cloud_reference_sunlight_at(medium, light, p);
      for (int c = 0; c < 3; ++c) {
        const double expected = 1.0 / std::numbers::pi * sun.y * sunlight[c];
        const double got = res.hdr.rgba[(size_t(y) * s.width + x) * 4 + c];
        const double unshadowed = 1.0 / std::numbers::pi * sun.y * s.atmosphere.sun_irradiance[c];
        // G of both, as fractions of the unshadowed ground.
        const double g_ref = expected / unshadowed, g_gpu = got / unshadowed;
        if (g_ref > 0.999) {
          ++beside;
          if (std::abs(g_gpu - 1.0) > 2e-3) ++beside_wrong;
          continue;
        }
        ++under;
        deepest = std::min(deepest, g_ref);
        sum2 += (g_gpu - g_ref) * (g_gpu - g_ref);
        if (std::abs(g_gpu - g_ref) > worst) {
          worst = std::abs(g_gpu - g_ref);
          where = "pixel (" + std::to_string(x) + "," + std::to_string(y) + "): G gpu " +
                  std::to_string(g_gpu) + ", reference " + std::to_string(g_ref);
        }
      }
    }
  const double rms = std::sqrt(sum2 / std::max(under, 1));
  std::cout << "cloud shadow on the ground: " << under << " samples under the cloud (deepest G "
            << deepest << "), RMS error of G " << rms << ", worst " << worst << " (" << where
            << "); " << beside << " beside it, " << beside_wrong << " not 1\n";
  EXPECT_GT(under, 3 * 500);
  EXPECT_LT(deepest, 0.2) << "the view must hold a dark shadow for the test to mean anything";
  EXPECT_GT(beside, 3 * 200);
  EXPECT_EQ(beside_wrong, 0);
  // Measured: RMS 0.0010, worst 0.0061 (of G, where the reference's G is
  // 0.976), over 1557 samples down to G = 3.5e-5; about 3x that allowed.
  EXPECT_LE(rms, 0.003);
  EXPECT_LE(worst, 0.02) << where;
}

}  // namespace
}  // namespace shafts
