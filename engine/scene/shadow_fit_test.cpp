// The shadow map's fit (engine/scene/shadow_fit.h): to the terrain, in a frame
// anchored to the scene, so the camera never changes the map; and the
// camera-relative matrix the shaders use agrees with it, at planet scale too.
#include "engine/scene/shadow_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <random>

#include "engine/scene/heightmap.h"

namespace shafts {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// A 5 km square of random hills, moved to `offset`.
FrameSpec hills(glm::dvec3 offset = glm::dvec3(0)) {
  Heightmap m;
  m.nx = m.nz = 33;
  m.origin = glm::dvec2(offset.x, offset.z) - 2500.0;
  m.spacing = {5000.0 / 32, 5000.0 / 32};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> h(0.0f, 600.0f);
  for (uint32_t i = 0; i < m.nx * m.nz; ++i) m.heights.push_back(float(offset.y) + h(rng));
  auto scene = std::make_shared<Scene>();
  scene->terrain.emplace();
  scene->terrain->mesh = grid_mesh(m);
  scene->terrain->heightmap = m;
  FrameSpec s;
  s.scene = scene;
  s.sun_direction = sun_direction(12 * kDeg, 40 * kDeg);
  s.camera.position = offset + glm::dvec3(300, 900, 1800);
  return s;
}

glm::dvec3 clip(const glm::dmat4& m, glm::dvec3 p) { return glm::dvec3(m * glm::dvec4(p, 1.0)); }

TEST(ShadowFit, HoldsEveryCasterAndIgnoresTheCamera) {
  FrameSpec s = hills();
  const ShadowFit f = shadow_map_fit(s);
  for (const glm::vec3& p : s.scene->terrain->mesh.positions) {
    glm::dvec3 c = clip(f.light_from_anchor, glm::dvec3(p) - f.anchor);
    ASSERT_LE(std::abs(c.x), 1.0 + 1e-12);
    ASSERT_LE(std::abs(c.y), 1.0 + 1e-12);
    ASSERT_GT(c.z, 0.0);  // the 1 m margin: no caster at the near plane
    ASSERT_LT(c.z, 1.0);
  }
  // Another camera anywhere, looking anywhere: the same fit, bit for bit.
  FrameSpec moved = s;
  moved.camera.position += glm::dvec3(-4000, 2500, 700);
  moved.camera.forward = glm::normalize(glm::dvec3(0.3, -0.2, 1));
  const ShadowFit g = shadow_map_fit(moved);
  EXPECT_EQ(g.anchor, f.anchor);
  EXPECT_EQ(g.light_from_anchor, f.light_from_anchor);
  // A new sun is a new fit.
  moved.sun_direction = sun_direction(30 * kDeg, 40 * kDeg);
  EXPECT_NE(shadow_map_fit(moved).light_from_anchor, f.light_from_anchor);
}

// What the shaders compute (float matrix times float camera-relative position)
// lands where the shadow-map pass drew the point (float matrix times world
// minus anchor), to a small fraction of a 2048 texel, near the origin and
// 1000 km from it.
TEST(ShadowFit, CameraRelativeMatrixAgreesWithTheAnchoredOneAtPlanetScale) {
  for (glm::dvec3 offset : {glm::dvec3(0), glm::dvec3(1.0e6, 0, -0.7e6)}) {
    FrameSpec s = hills(offset);
    const ShadowFit f = shadow_map_fit(s);
    const glm::mat4 camera_relative(shadow_fit(s));
    const glm::mat4 anchored(f.light_from_anchor);
    const glm::vec3 cam(s.camera.position), anchor(f.anchor);
    double worst = 0;
    for (const glm::vec3& p : s.scene->terrain->mesh.positions) {
      glm::vec4 a = camera_relative * glm::vec4(p - cam, 1.0f);
      glm::vec4 b = anchored * glm::vec4(p - anchor, 1.0f);
      worst = std::max({worst, double(std::abs(a.x - b.x)), double(std::abs(a.y - b.y))});
    }
    // One texel of a 2048 map is 2 / 2048 ~ 1e-3 in clip units.
    EXPECT_LT(worst, 0.05 * 2.0 / 2048) << "offset " << offset.x;
  }
}

// A mesh built without its bounds is refused, not fitted with NaN.
TEST(ShadowFit, AMeshWithoutBoundsIsRefused) {
  FrameSpec s = hills();
  EXPECT_EQ(frame_spec_problem(s), "");
  auto scene = std::make_shared<Scene>(*s.scene);
  scene->terrain->mesh.bounds = Box3{};
  s.scene = scene;
  EXPECT_NE(frame_spec_problem(s).find("bounds"), std::string::npos);
}

TEST(ShadowFit, IdentityWithoutTerrain) {
  FrameSpec s;
  EXPECT_EQ(shadow_fit(s), glm::dmat4(1.0));
  EXPECT_EQ(shadow_map_fit(s).light_from_anchor, glm::dmat4(1.0));
}

}  // namespace
}  // namespace shafts
