// CPU tests of the shafts references (engine/reference/shaft_reference.h): the swept-box
// shadow interval against point-by-point sun-ray tests, the closed form
// against brute-force quadrature, the analytic scene's mesh, and the link
// between the closed form and the double-precision atmosphere
// (engine/core/atmosphere.cpp) for the huge-radius, huge-scale-height medium the
// GPU renders.
#include "engine/reference/shaft_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "engine/core/numerics.h"

namespace shafts {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

bool in_shadow(const Aabb& box, const glm::dvec3& p, const glm::dvec3& sun) {
  return ray_box_entry(box, p, sun).has_value();
}

TEST(ShaftReference, RayBoxEntry) {
  Aabb b{{-1, -1, -1}, {1, 1, 1}};
  EXPECT_DOUBLE_EQ(*ray_box_entry(b, {0, 0, 5}, {0, 0, -1}), 4.0);
  EXPECT_DOUBLE_EQ(*ray_box_entry(b, {0, 0, 0}, {0, 0, -1}), 0.0);
  EXPECT_FALSE(ray_box_entry(b, {0, 0, 5}, {0, 0, 1}).has_value());
  EXPECT_FALSE(ray_box_entry(b, {3, 0, 5}, {0, 0, -1}).has_value());
}

TEST(ShaftReference, SweptBoxIntervalMatchesPointwiseSunRayTests) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0, nonempty = 0;
  for (int trial = 0; trial < 300; ++trial) {
    glm::dvec3 c(u(rng) * 50, 10 + u(rng) * 10, u(rng) * 50);
    glm::dvec3 half(1 + 20 * std::abs(u(rng)), 1 + 20 * std::abs(u(rng)),
                    1 + 20 * std::abs(u(rng)));
    Aabb box{c - half, c + half};
    glm::dvec3 sun = glm::normalize(glm::dvec3(u(rng), 0.05 + std::abs(u(rng)), u(rng)));
    glm::dvec3 o(u(rng) * 80, 1 + std::abs(u(rng)) * 30, u(rng) * 80);
    // Most rays aim at a point of the shadow; some anywhere.
    glm::dvec3 target =
        c - 40.0 * std::abs(u(rng)) * sun + 15.0 * glm::dvec3(u(rng), u(rng), u(rng));
    glm::dvec3 d = trial % 4 == 0 ? glm::dvec3(u(rng), u(rng), u(rng)) : target - o;
    if (glm::length(d) < 1e-6) d = {0, -1, 0};
    d = glm::normalize(d);
    const double t_max = 200.0;
    auto iv = swept_box_interval(box, sun, o, d, 0.0, t_max);
    const int n = 4000;
    const double dt = t_max / n;
    double first = -1, last = -1;
    for (int i = 0; i <= n; ++i) {
      double t = i * dt;
      if (in_shadow(box, o + t * d, sun)) {
        if (first < 0) first = t;
        last = t;
      }
    }
    if (first < 0) {
      // Nothing sampled: the interval, if any, is shorter than a step.
      if (iv) {
        EXPECT_LT(iv->b - iv->a, 2 * dt) << "trial " << trial;
      }
    } else {
      ASSERT_TRUE(iv.has_value()) << "trial " << trial;
      EXPECT_NEAR(iv->a, first, dt * 1.0001) << "trial " << trial;
      EXPECT_NEAR(iv->b, last, dt * 1.0001) << "trial " << trial;
      ++nonempty;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 300);
  EXPECT_GT(nonempty, 150);  // the test must see shadows, not only misses
}

TEST(ShaftReference, ClosedFormMatchesQuadrature) {
  AtmosphereParams p;
  p.mie_scattering = 1.2e-5;
  p.mie_extinction = 1.33e-5;
  p.ground_radius = 1e8;
  p.top_radius = 1e8 + 8000;
  ConstantMedium m = constant_medium(p);
  for (double sun_alt : {5.0, 30.0, 80.0})
    for (double pitch : {-40.0, -5.0, 10.0}) {
      glm::dvec3 sun = sun_direction(sun_alt * kDeg, 20 * kDeg);
      glm::dvec3 d(0, std::sin(pitch * kDeg), -std::cos(pitch * kDeg));
      glm::dvec3 o(0, 400, 0);
      double a = 300, b = 2500;
      glm::dvec3 cf = constant_medium_inscatter(m, o, d, sun, a, b);
      double nu = glm::dot(d, sun);
      glm::dvec3 ps = m.rayleigh_scattering * rayleigh_phase(nu) +
                      glm::dvec3(m.mie_scattering * cornette_shanks_phase(nu, m.mie_g));
      glm::dvec3 q(0.0);
      const int n = 64;
      for (int i = 0; i < n; ++i) {
        double t0 = a + (b - a) * i / n, t1 = a + (b - a) * (i + 1) / n;
        q += integrate_gauss_legendre<8>(
            [&](double t) {
              glm::dvec3 x = o + t * d;
              double to_top = (m.top - x.y) / sun.y;
              return ps * glm::exp(-m.extinction * (t + to_top));
            },
            t0, t1);
      }
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(cf[c], q[c], 1e-12 * std::abs(q[c]))
            << "sun " << sun_alt << " pitch " << pitch << " channel " << c;
    }
}

TEST(ShaftReference, HugeRadiusAtmosphereIsTheConstantMedium) {
  // The medium the GPU renders for the analytic case (finite but huge radius
  // and scale heights) against the closed form's flat constant medium: the
  // double-precision atmosphere's in-scattering along unshadowed rays.
  WallSceneParams w;
  Scene s = make_wall_scene(w);
  const AtmosphereParams& p = s.atmosphere;
  ConstantMedium m = constant_medium(p);
  glm::dvec3 sun = s.sun.direction;
  for (double pitch : {-10.0, -25.0, -40.0}) {
    glm::dvec3 d(0.3 * std::sin(pitch * kDeg), std::sin(pitch * kDeg), -std::cos(pitch * kDeg));
    d = glm::normalize(d);
    glm::dvec3 o = w.camera;
    double t_end = -o.y / d.y;
    SkyRadianceComponents c = inscattering_components(p, o.y, d, sun, t_end);
    glm::dvec3 ref = apply_phase_functions(p, c, glm::dot(d, sun));
    glm::dvec3 cf = constant_medium_inscatter(m, o, d, sun, 0.0, t_end);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(cf[k], ref[k], 2e-4 * ref[k]) << "pitch " << pitch << " channel " << k;
  }
}

TEST(ShaftReference, WallSceneMeshIsClosedAndFacesOutward) {
  WallSceneParams w;
  Scene s = make_wall_scene(w);
  const TriangleMesh& m = s.terrain->mesh;
  ASSERT_EQ(m.indices.size(), 7u * 6u);
  ASSERT_EQ(m.positions.size(), m.normals.size());
  glm::dvec3 centre = 0.5 * (w.wall.lo + w.wall.hi);
  for (size_t i = 0; i < m.indices.size(); i += 3) {
    glm::dvec3 a = m.positions[m.indices[i]], b = m.positions[m.indices[i + 1]],
               c = m.positions[m.indices[i + 2]];
    glm::dvec3 n = glm::normalize(glm::cross(b - a, c - a));
    EXPECT_GT(glm::dot(n, glm::dvec3(m.normals[m.indices[i]])), 0.999);
    if (i >= 6) {  // wall faces point away from the wall's centre
      glm::dvec3 mid = (a + b + c) / 3.0;
      EXPECT_GT(glm::dot(n, mid - centre), 0.0) << "triangle " << i / 3;
    } else {
      EXPECT_GT(n.y, 0.999);
    }
  }
}

TEST(ShaftReference, WallMissingInscatterMatchesBruteForce) {
  WallSceneParams w;
  Scene s = make_wall_scene(w);
  ConstantMedium m = constant_medium(s.atmosphere);
  glm::dvec3 sun = s.sun.direction;
  int shadowed_rays = 0;
  for (double pitch = -8.0; pitch >= -42.0; pitch -= 2.0)
    for (double yaw : {-10.0, 0.0, 15.0}) {
      glm::dvec3 d(std::sin(yaw * kDeg) * std::cos(pitch * kDeg), std::sin(pitch * kDeg),
                   -std::cos(yaw * kDeg) * std::cos(pitch * kDeg));
      glm::dvec3 o = w.camera;
      glm::dvec3 cf = wall_missing_inscatter(w, s.atmosphere, o, d, sun);
      auto end = wall_scene_hit(w, o, d);
      ASSERT_TRUE(end.has_value());
      const int n = 20000;
      double nu = glm::dot(d, sun);
      glm::dvec3 ps = m.rayleigh_scattering * rayleigh_phase(nu) +
                      glm::dvec3(m.mie_scattering * cornette_shanks_phase(nu, m.mie_g));
      glm::dvec3 bf(0.0);
      for (int i = 0; i < n; ++i) {
        double t = (i + 0.5) * *end / n;
        glm::dvec3 x = o + t * d;
        if (!in_shadow(w.wall, x, sun)) continue;
        bf += ps * glm::exp(-m.extinction * (t + (m.top - x.y) / sun.y)) * (*end / n);
      }
      if (bf.b > 0) ++shadowed_rays;
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(cf[k], bf[k], 2e-3 * std::max(bf[k], 1e-9) + 1e-12)
            << "pitch " << pitch << " yaw " << yaw;
    }
  EXPECT_GT(shadowed_rays, 10);
}

}  // namespace
}  // namespace shafts
