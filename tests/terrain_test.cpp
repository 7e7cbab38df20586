// Paper steps 2-3 against independent CPU references: the aerial perspective
// of terrain pixels against the double-precision integral along their view
// rays (engine/core/atmosphere.cpp), and shadow-map visibility against an exact
// ray test on the heightmap (engine/scene/heightmap.cpp).
#include <cmath>
#include <numbers>

#include "engine/app/stability.h"
#include "engine/core/atmosphere.h"
#include "engine/frame/renderer.h"
#include "engine/scene/scene.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

using test::GpuTest;

const Heightmap& hm_of(const Scene& s) { return *s.terrain->heightmap; }

std::shared_ptr<const Scene> valley() {
  return std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf"));
}

// The world-space ray through the centre of pixel (x, y), as the GPU builds it.
glm::dvec3 pixel_ray(const FrameSpec& s, double x, double y) {
  glm::dmat4 inv(make_uniforms(s).inv_view_proj);
  glm::dvec4 p =
      inv * glm::dvec4(2.0 * (x + 0.5) / s.width - 1.0, 2.0 * (y + 0.5) / s.height - 1.0, 0.5, 1.0);
  return glm::normalize(glm::dvec3(p) / p.w);
}

// A rotation taking the camera's local zenith to +Y, so the CPU reference
// (camera at (0, R + h, 0)) sees the same geometry as the GPU, which works in
// the camera's local frame.
glm::dmat3 to_local_frame(const FrameSpec& s) {
  glm::dvec3 up = glm::normalize(s.camera.position - glm::dvec3(0, -s.atmosphere.ground_radius, 0));
  glm::dvec3 y(0, 1, 0);
  glm::dvec3 axis = glm::cross(up, y);
  double sin_a = glm::length(axis), cos_a = glm::dot(up, y);
  if (sin_a < 1e-15) return glm::dmat3(1.0);
  axis /= sin_a;
  glm::dmat3 k(0, axis.z, -axis.y, -axis.z, 0, axis.x, axis.y, -axis.x, 0);
  return glm::dmat3(1.0) + sin_a * k + (1 - cos_a) * k * k;
}

// Whether pixel (x, y), whose ray meets the terrain at t, lies on a
// silhouette: a neighbouring pixel's ray misses the terrain or lands more
// than `tolerance` t nearer or farther, so the pixel centre may sit on either
// side of the edge.
bool on_silhouette(const Heightmap& hm, const FrameSpec& s, uint32_t x, uint32_t y, double t,
                   double tolerance) {
  for (auto [dx, dy] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
    auto tn = hm.intersect({s.camera.position, pixel_ray(s, x + dx, y + dy)});
    if (!tn || std::abs(*tn - t) > tolerance * t) return true;
  }
  return false;
}

TEST_F(GpuTest, AerialPerspectiveOfTerrainMatchesTheCpuIntegral) {
  auto scene = valley();
  Renderer r(validated());
  FrameSpec s = spec_from_scene(scene);
  s.width = 96;
  s.height = 54;
  s.terrain_albedo = 0;  // the pixel is then the aerial perspective alone
  s.terrain_ambient = 0;
  s.shaft_method = ShaftMethod::None;  // steps 2-3: the medium without shadows
  RenderResult res = r.render(s);
  const Heightmap& hm = *scene->terrain->heightmap;
  glm::dmat3 local = to_local_frame(s);
  double altitude = altitude_of(s.camera.position, s.atmosphere.ground_radius);
  double worst = 0;
  int samples = 0;
  std::string where;
  for (uint32_t y = 1; y + 1 < s.height; y += 3)
    for (uint32_t x = 1; x + 1 < s.width; x += 3) {
      glm::dvec3 dir = pixel_ray(s, x, y);
      auto t = hm.intersect({s.camera.position, dir});
      if (!t) continue;
      if (on_silhouette(hm, s, x, y, *t, 0.25)) continue;
      SkyRadianceComponents c =
          inscattering_components(s.atmosphere, altitude, local * dir, local * s.sun_direction, *t);
      glm::dvec3 ref = apply_phase_functions(s.atmosphere, c, glm::dot(dir, s.sun_direction));
      const float* px = &res.hdr.rgba[(size_t(y) * s.width + x) * 4];
      for (int k = 0; k < 3; ++k) {
        double rel = std::abs(px[k] - ref[k]) / ref[k];
        if (rel > worst) {
          worst = rel;
          where = "pixel (" + std::to_string(x) + "," + std::to_string(y) + ") at " +
                  std::to_string(*t) + " m: gpu " + std::to_string(px[k]) + " cpu " +
                  std::to_string(ref[k]);
        }
      }
      ++samples;
    }
  EXPECT_GT(samples, 100);
  EXPECT_LE(worst, 1e-2) << where;
  std::cout << "aerial perspective: max relative error " << worst << " over " << samples
            << " terrain pixels (" << where << ")\n";
}

// The aerial perspective of terrain seen from far above, against the same
// CPU integral: the scattering volume's depth slices lie far apart there, and
// a view ray that meets the terrain goes on steeply into the ground, where
// the volume's march once took exp(-h / H) at h < 0 (scatter_volume.comp).
// Measured (relative RMS / max over the terrain's pixels, 192 x 108):
//   the stability case "camera at 200 km looking at the terrain and the
//   limb", the volume out to 456 km: 0.41 / 1.8 before, 0.099 / 0.52 with the
//   air below the ground at the ground's density; out to 466 km, the
//   subtract methods' reach that every method now takes
//   (passes/scatter_volume.cpp): 0.069 / 0.40, the bounds being that times
//   1.5. What is left is the volume's depth resolution (32 quadratic slices,
//   ~29 km apart at the terrain, while a ray to the valley's floor crosses
//   the lowest 8 km of air, one Rayleigh scale height, in its last 19 km);
//   8 km up looking down at 35 deg: max 0.0072 either way out to the
//   terrain's farthest corner, 0.0096 out to the subtract methods' reach;
//   bound 0.015 (stopping the integral at the ground instead gave 0.0296).
struct TerrainAerialError {
  double rms = 0, max = 0;
  int pixels = 0;
};
TerrainAerialError terrain_aerial_error(Renderer& r, FrameSpec s) {
  s.terrain_albedo = 0;  // the pixel is then the aerial perspective alone
  s.terrain_ambient = 0;
  s.shaft_method = ShaftMethod::None;
  RenderResult res = r.render(s);
  const Heightmap& hm = *s.scene->terrain->heightmap;
  glm::dmat3 local = to_local_frame(s);
  double altitude = altitude_of(s.camera.position, s.atmosphere.ground_radius);
  TerrainAerialError e;
  double sum2 = 0, ref2 = 0;
  for (uint32_t y = 1; y + 1 < s.height; ++y)
    for (uint32_t x = 1; x + 1 < s.width; ++x) {
      glm::dvec3 dir = pixel_ray(s, x, y);
      auto t = hm.intersect({s.camera.position, dir});
      if (!t) continue;
      // From far away every pixel spans a range of distances, so the
      // neighbours must agree within 1%.
      if (on_silhouette(hm, s, x, y, *t, 0.01)) continue;
      SkyRadianceComponents c =
          inscattering_components(s.atmosphere, altitude, local * dir, local * s.sun_direction, *t);
      glm::dvec3 ref = apply_phase_functions(s.atmosphere, c, glm::dot(dir, s.sun_direction));
      const float* px = &res.hdr.rgba[(size_t(y) * s.width + x) * 4];
      for (int k = 0; k < 3; ++k) {
        e.max = std::max(e.max, std::abs(px[k] - ref[k]) / ref[k]);
        sum2 += (px[k] - ref[k]) * (px[k] - ref[k]);
        ref2 += ref[k] * ref[k];
      }
      ++e.pixels;
    }
  e.rms = std::sqrt(sum2 / std::max(ref2, 1e-300));
  return e;
}

TEST_F(GpuTest, AerialPerspectiveOfTerrainFromSpaceMatchesTheCpuIntegral) {
  Renderer r(validated());
  const std::string name = "camera at 200 km looking at the terrain and the limb";
  FrameSpec s = spec_from_scene(valley());
  s.width = 192;
  s.height = 108;
  bool found = false;
  for (const StabilityCase& c : stability_cases())
    if (c.name == name) {
      c.modify(s);
      found = true;
    }
  ASSERT_TRUE(found) << name;
  TerrainAerialError e = terrain_aerial_error(r, s);
  EXPECT_GT(e.pixels, 50);
  EXPECT_LE(e.rms, 0.11);
  EXPECT_LE(e.max, 0.6);
  std::cout << "from 200 km: relative RMS " << e.rms << ", max " << e.max << " over " << e.pixels
            << " terrain pixels\n";
}

TEST_F(GpuTest, AerialPerspectiveOfTerrainFromAboveMatchesTheCpuIntegral) {
  Renderer r(validated());
  FrameSpec s = spec_from_scene(valley());
  s.width = 192;
  s.height = 108;
  const double h = 8000, pitch = 35 * std::numbers::pi / 180;
  s.camera = camera_looking_at({0, h, h / std::tan(pitch)}, {0, 0, 0}, 50 * std::numbers::pi / 180);
  TerrainAerialError e = terrain_aerial_error(r, s);
  EXPECT_GT(e.pixels, 1000);
  EXPECT_LE(e.max, 0.015);
  std::cout << "from 8 km: relative RMS " << e.rms << ", max " << e.max << " over " << e.pixels
            << " terrain pixels\n";
}

// Exact visibility of the sun from a surface point: a ray toward the sun
// misses the heightfield (started a little off the surface).
bool cpu_lit(const Heightmap& hm, glm::dvec3 p, glm::dvec3 sun) {
  return !hm.intersect({p + sun * 0.5, sun}).has_value();
}

class ShadowMapAgreement : public GpuTest, public ::testing::WithParamInterface<uint32_t> {};

TEST_P(ShadowMapAgreement, VisibilityMatchesExactRayTestAwayFromShadowEdges) {
  auto scene = valley();
  Renderer r(validated());
  FrameSpec s = spec_from_scene(scene);
  s.width = 160;
  s.height = 90;
  s.shadow_map_size = GetParam();
  // Seen from the scene's camera the valley floor is mostly flat and lit, so
  // look straight down on the whole terrain from 9 km with a low sun instead:
  // long cast shadows then cover sunlit slopes in view.
  glm::dvec2 centre = 0.5 * (hm_of(*scene).extent_min() + hm_of(*scene).extent_max());
  s.camera = camera_looking_at({centre.x, 9000.0, centre.y}, {centre.x, 0.0, centre.y},
                               70.0 * std::numbers::pi / 180, {0, 0, -1});
  s.width = s.height = 128;
  // Sun along the grid's z axis at 8 degrees: of the directions tried (6-15
  // degrees, three azimuths) the one with the most disagreement (99.8%).
  s.sun_direction = sun_direction(8.0 * std::numbers::pi / 180, 0.0);
  // No medium: the pixel is albedo/pi * I_s * max(n.l, 0) * V.
  s.atmosphere.rayleigh_scattering = glm::dvec3(0);
  s.atmosphere.mie_scattering = s.atmosphere.mie_extinction = 0;
  s.terrain_albedo = 1;
  s.terrain_ambient = 0;
  s.shaft_method = ShaftMethod::None;
  RenderResult res = r.render(s);
  FrameSpec unshadowed = s;
  unshadowed.surface_shadows = false;
  RenderResult open_sky = r.render(unshadowed);  // the same pixels as if nothing cast a shadow
  gpu::FrameUniforms u = make_uniforms(s);
  const double texel = std::abs(u.shadow_texel);
  const Heightmap& hm = *scene->terrain->heightmap;
  glm::dvec3 sun = glm::normalize(s.sun_direction);
  glm::dvec3 helper = std::abs(sun.y) < 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  glm::dvec3 ax = glm::normalize(glm::cross(helper, sun)), ay = glm::cross(sun, ax);
  int compared = 0, agree = 0, hits = 0, facing = 0, shadowed = 0;
  for (uint32_t y = 0; y < s.height; y += 2)
    for (uint32_t x = 0; x < s.width; x += 2) {
      glm::dvec3 dir = pixel_ray(s, x, y);
      auto t = hm.intersect({s.camera.position, dir});
      if (!t) continue;
      ++hits;
      glm::dvec3 p = s.camera.position + dir * *t;
      auto n = hm.normal_at(p.x, p.z);
      if (!n) continue;
      double ndotl = glm::dot(*n, sun);
      if (ndotl < 0.15) continue;  // V is unreadable on grazing or back-facing slopes
      ++facing;
      bool lit = cpu_lit(hm, p, sun);
      // Farther than two shadow-map texels from a shadow edge: the exact
      // visibility is the same at points displaced by two texels across the
      // sun's view (and the silhouette test below keeps the pixel off edges).
      bool far_from_edge = true;
      for (int k = 0; k < 8 && far_from_edge; ++k) {
        double a = k * std::numbers::pi / 4;
        glm::dvec3 q = p + 2.0 * texel * (std::cos(a) * ax + std::sin(a) * ay);
        auto h = hm.height_at(q.x, q.z);
        if (!h) {
          far_from_edge = false;
          break;
        }
        // Move along the sun direction back onto the surface near q.
        q.y = *h;
        if (cpu_lit(hm, q, sun) != lit) far_from_edge = false;
      }
      if (!far_from_edge) continue;
      const float* px = &res.hdr.rgba[(size_t(y) * s.width + x) * 4];
      // GPU visibility V = shadowed / unshadowed radiance of the same pixel
      // (the GPU's own normals and irradiance cancel).
      double v = px[0] / std::max(open_sky.hdr.rgba[(size_t(y) * s.width + x) * 4], 1e-30f);
      bool gpu_lit = v > 0.5;
      ++compared;
      if (!lit) ++shadowed;
      if (gpu_lit == lit) ++agree;
    }
  double fraction = double(agree) / std::max(compared, 1);
  std::cout << "shadow map " << s.shadow_map_size << "^2 (texel " << texel << " m): " << agree
            << "/" << compared << " = " << fraction * 100 << "% agree (of " << hits
            << " terrain pixels, " << facing << " facing the sun, " << shadowed
            << " of the compared in shadow)\n";
  EXPECT_GT(compared, 500);
  EXPECT_GT(shadowed, compared / 10) << "the view must hold shadows for the test to mean anything";
  EXPECT_GE(fraction, 0.99);
}

INSTANTIATE_TEST_SUITE_P(Sizes, ShadowMapAgreement, ::testing::Values(1024u, 2048u));

bool draws_shadow_map(const RenderResult& r) {
  return r.graph_text.find("shadow_map (graphics)") != std::string::npos;
}

// The shadow map is fitted to the terrain, not to the camera
// (engine/scene/shadow_fit.h), and kept across frames: a moved and turned
// camera reuses it (no shadow_map pass) and renders bit for bit what a fresh
// renderer renders for that camera; a new sun or a new size redraws it (and
// still matches a fresh renderer). With shafts, so their slices read the kept
// map too.
TEST_F(GpuTest, ShadowMapIsKeptWhileTheCameraMovesAndRedrawnForANewSun) {
  FrameSpec s = spec_from_scene(valley());
  s.width = 64;
  s.height = 36;
  s.shadow_map_size = 512;
  ASSERT_TRUE(s.has_shafts());
  Renderer r(validated());
  EXPECT_TRUE(draws_shadow_map(r.render(s)));
  EXPECT_FALSE(draws_shadow_map(r.render(s)));  // the same view: steady

  FrameSpec moved = s;
  moved.camera.position += glm::dvec3(400, 60, -300);
  moved.camera.forward = glm::normalize(moved.camera.forward + glm::dvec3(0.3, -0.05, 0));
  moved.camera.up = glm::normalize(
      glm::cross(glm::cross(moved.camera.forward, glm::dvec3(0, 1, 0)), moved.camera.forward));
  const RenderResult kept = r.render(moved);
  EXPECT_FALSE(draws_shadow_map(kept)) << kept.graph_text;
  const RenderResult fresh = Renderer(validated()).render(moved);
  EXPECT_TRUE(draws_shadow_map(fresh));
  EXPECT_EQ(kept.hdr.rgba, fresh.hdr.rgba);
  EXPECT_EQ(kept.ldr.rgba, fresh.ldr.rgba);

  FrameSpec new_sun = moved;
  new_sun.sun_direction = glm::normalize(new_sun.sun_direction + glm::dvec3(0.2, 0.05, 0.1));
  const RenderResult redrawn = r.render(new_sun);
  EXPECT_TRUE(draws_shadow_map(redrawn));
  EXPECT_EQ(redrawn.hdr.rgba, Renderer(validated()).render(new_sun).hdr.rgba);
  ASSERT_NE(redrawn.hdr.rgba, kept.hdr.rgba) << "the new sun must change the frame";

  FrameSpec resized = new_sun;  // `--shadow-map-size` between frames: a new image
  resized.shadow_map_size = 256;
  const RenderResult smaller = r.render(resized);
  EXPECT_TRUE(draws_shadow_map(smaller));
  EXPECT_EQ(smaller.hdr.rgba, Renderer(validated()).render(resized).hdr.rgba);
  EXPECT_FALSE(draws_shadow_map(r.render(resized)));
  EXPECT_TRUE(draws_shadow_map(r.render(new_sun)));  // and back
}

// One renderer, a sequence of scenes that each live only for their frame:
// every frame must equal a fresh renderer's frame of the same scene, even
// when a new scene is allocated where a freed one was: recognising the
// uploaded terrain by the scene's address would draw the previous scene's
// (here: moved) terrain.
TEST_F(GpuTest, ASceneAtAFreedScenesAddressGetsItsOwnTerrain) {
  const Scene original = load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf");
  auto scene = [&](bool moved) {
    auto s = std::make_shared<Scene>(original);
    if (moved) {
      for (glm::vec3& p : s->terrain->mesh.positions) p.y -= 3000.0f;  // sunk out of view
      s->terrain->mesh.bounds = bounds_of(s->terrain->mesh.positions);
      chunk_terrain(*s->terrain);
    }
    FrameSpec f = spec_from_scene(std::move(s));
    f.width = 32;
    f.height = 18;
    f.shaft_method = ShaftMethod::None;
    return f;
  };
  std::vector<float> expected[2];
  for (int moved = 0; moved < 2; ++moved)
    expected[moved] = Renderer(validated()).render(scene(moved)).hdr.rgba;
  ASSERT_NE(expected[0], expected[1]) << "the sunk terrain must change the frame";
  Renderer r(validated());
  for (int i = 0; i < 4; ++i) {
    const int moved = i % 2;
    EXPECT_EQ(r.render(scene(moved)).hdr.rgba, expected[moved]) << "frame " << i;
  }
}

}  // namespace
}  // namespace shafts
