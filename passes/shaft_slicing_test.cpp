// The shafts' slicing geometry (passes/shaft_slicing.h) on the CPU: the
// slices' normal, the shielded volume's bound against the exact shadow test,
// its coverage, and the drawn polygons.
#include "passes/shaft_slicing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <string>

#include "engine/scene/scene.h"
#include "engine/scene/shadow_fit.h"
#include "tests/sample_scenes.h"

namespace shafts {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

using test::sample_scene;
using test::small;

// The camera-relative rays through pixel centres (the projection the GPU
// uses, in double).
struct PixelRays {
  explicit PixelRays(const FrameSpec& s)
      : inv(glm::inverse(view_projection(s))), w(s.width), h(s.height) {}
  glm::dvec3 operator()(double x, double y) const {
    glm::dvec4 p = inv * glm::dvec4(2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / h - 1.0, 0.5, 1.0);
    return glm::normalize(glm::dvec3(p) / p.w);
  }
  glm::dmat4 inv;
  double w, h;
};

Polytope joined_for_test(const Polytope& a, const Polytope& b) {
  Polytope r = a;
  r.insert(r.end(), b.begin(), b.end());
  return r;
}

TEST(ShaftSlicing, NormalIsTheHalfAngleVectorFacingAwayFromTheCamera) {
  FrameSpec s = small(sample_scene("valley"), 64, 36);
  const glm::dvec3 v = s.camera.forward;
  for (double az : {-170.0, -90.0, -20.0, 0.0, 45.0, 135.0})
    for (double alt : {5.0, 30.0, 70.0}) {
      s.sun_direction = sun_direction(alt * kDeg, az * kDeg);
      ShaftSlicing sl = shaft_slicing(s);
      const glm::dvec3 l = s.sun_direction, n = sl.normal;
      EXPECT_NEAR(glm::length(n), 1.0, 1e-12);
      EXPECT_GT(glm::dot(n, v), std::cos(45.0 * kDeg) - 1e-9);
      // n bisects v and +-l: equal angles to both.
      const glm::dvec3 lp = glm::dot(l, v) >= 0 ? l : -l;
      EXPECT_NEAR(glm::dot(n, v), glm::dot(n, lp), 1e-9);
      EXPECT_NEAR(glm::dot(glm::cross(v, lp), n), 0.0, 1e-9);  // in their plane
    }
  s.sun_direction = v;  // exactly ahead
  EXPECT_NEAR(glm::dot(shaft_slicing(s).normal, v), 1.0, 1e-12);
  s.sun_direction = -v;  // exactly behind
  EXPECT_NEAR(glm::dot(shaft_slicing(s).normal, v), 1.0, 1e-12);
}

// Every point in view that the terrain shadows (exact heightmap test toward
// the sun) and that the shadow map can see lies inside the bound and inside
// the slices' range: the bound is conservative.
TEST(ShaftSlicing, BoundHoldsEveryShadowedPointInView) {
  auto scene = sample_scene("valley");
  const Heightmap& hm = *scene->terrain->heightmap;
  for (double az_offset : {0.0, 60.0, -60.0}) {
    FrameSpec s = small(scene, 96, 54);
    SunAngles a = sun_angles(s.sun_direction);
    s.sun_direction = sun_direction(a.altitude, a.azimuth + az_offset * kDeg);
    ShaftSlicing sl = shaft_slicing(s);
    ASSERT_EQ(sl.bounds.size(), 1u);
    ASSERT_GT(sl.count, 0u);
    glm::dmat4 light = shadow_fit(s);
    PixelRays pixel_ray(s);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int shadowed = 0, outside_map = 0;
    for (int i = 0; i < 20000; ++i) {
      glm::dvec3 d = pixel_ray(u(rng) * s.width - 0.5, u(rng) * s.height - 0.5);
      auto end = hm.intersect({s.camera.position, d});
      double t_end = end ? *end : 40000.0;
      double t = std::sqrt(u(rng)) * t_end;  // more samples near the surfaces, where shadows are
      glm::dvec3 p = s.camera.position + t * d;
      if (!hm.intersect({p, s.sun_direction}).has_value()) continue;  // lit
      glm::dvec4 c = light * glm::dvec4(p - s.camera.position, 1.0);
      if (std::abs(c.x) > 1 || std::abs(c.y) > 1) {
        ++outside_map;  // the shadow map reads lit there: V = 1 for every method
        continue;
      }
      ++shadowed;
      glm::dvec3 rel = p - s.camera.position;
      for (const HalfSpace& h : sl.bounds[0])
        ASSERT_LE(glm::dot(glm::dvec3(h), rel), h.w + 1e-6) << "point " << i << " outside";
      double dd = glm::dot(rel, sl.normal);
      EXPECT_GE(dd, sl.bound_min - 1e-6);
      EXPECT_LE(dd, sl.bound_max + 1e-6);
    }
    std::cout << "sun azimuth +" << az_offset << ": " << shadowed
              << " shadowed points inside the bound, " << outside_map
              << " outside the shadow map; coverage " << sl.coverage << "\n";
    EXPECT_GT(shadowed, az_offset == 0.0 ? 1000 : 100);
    EXPECT_LT(outside_map, shadowed / 50 + 1);
  }
}

// Decision 3 (how tight the bound is), measured: the slices' depth range as a
// fraction of the view volume's, with the bound as built and with its height
// range left out (the shadow map's volume alone), which must span at least as
// much (the bound is a subset of it).
TEST(ShaftSlicing, CoverageOfTheBoundAndOfALooserOne) {
  for (const char* name : {"valley", "cumulus"}) {
    FrameSpec s = small(sample_scene(name), 640, 480);
    auto t0 = std::chrono::steady_clock::now();
    ShaftSlicing sl = shaft_slicing(s);
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_GT(sl.count, 0u);
    const double view = sl.view_max - sl.view_min;
    auto coverage = [&](const std::vector<Polytope>& bounds) {
      double lo = 1e300, hi = -1e300;
      for (const Polytope& b : bounds)
        if (auto e = polytope_extent(joined_for_test(b, sl.view), sl.normal)) {
          lo = std::min(lo, e->first);
          hi = std::max(hi, e->second);
        }
      if (lo < 10.0 * s.camera.znear) lo = 0.0;  // as shaft_slicing snaps it
      return (std::min(hi, sl.view_max) - std::max(lo, 0.0)) / view;
    };
    std::vector<Polytope> loose = sl.bounds;
    loose[0].resize(5);  // light-space x, y in [-1, 1], depth >= 0
    double tight = coverage(sl.bounds), map_only = coverage(loose);
    ShaftSlicing looser = sl;
    looser.bounds = loose;
    double fill = shaft_fill(shaft_slice_polygons(s, sl), sl.count);
    double loose_fill = shaft_fill(shaft_slice_polygons(s, looser), sl.count);
    std::cout << name << ": view volume " << view / 1000 << " km deep along n; the slices span "
              << sl.coverage * 100 << "% of it (" << (sl.bound_max - sl.bound_min) / 1000
              << " km) and cover " << fill * 100
              << "% of the screen each on average; the shadow map's volume alone would span "
              << map_only * 100 << "% and cover " << loose_fill * 100 << "%; slicing planned in "
              << ms << " ms\n";
    EXPECT_NEAR(tight, sl.coverage, 1e-9);
    EXPECT_LE(tight, map_only + 1e-9);
    EXPECT_LE(fill, loose_fill + 1e-9);
    EXPECT_GT(sl.coverage, 0.0);
    EXPECT_LT(sl.coverage, 0.5);
  }
}

TEST(ShaftSlicing, PolygonsAreTheSliceInsideTheBound) {
  FrameSpec s = small(sample_scene("valley"), 96, 54);
  ShaftSlicing sl = shaft_slicing(s);
  std::vector<SlicePolygon> polys = shaft_slice_polygons(s, sl);
  ASSERT_FALSE(polys.empty());
  ASSERT_LE(polys.size(), sl.count);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PixelRays pixel_ray(s);
  Polytope bound = joined_for_test(sl.bounds[0], sl.view);
  int tested = 0;
  for (const SlicePolygon& p : polys) {
    ASSERT_GE(p.ndc.size(), 3u);
    ASSERT_LE(p.ndc.size(), kMaxSliceVertices);
    for (const glm::dvec2& q : p.ndc) {
      EXPECT_LE(std::abs(q.x), 1.0);
      EXPECT_LE(std::abs(q.y), 1.0);
    }
    // Pixels whose ray meets the plane inside the bound are inside the polygon.
    for (int i = 0; i < 200; ++i) {
      double x = u(rng) * s.width, y = u(rng) * s.height;
      glm::dvec3 d = pixel_ray(x - 0.5, y - 0.5);
      double c = glm::dot(d, sl.normal);
      if (c <= 0) continue;
      glm::dvec3 rel = d * (p.d / c);
      bool inside = true;
      for (const HalfSpace& h : bound)
        if (glm::dot(glm::dvec3(h), rel) > h.w) inside = false;
      if (!inside) continue;
      ++tested;
      glm::dvec2 ndc(2.0 * x / s.width - 1.0, 2.0 * y / s.height - 1.0);
      // Counter-clockwise convex polygon: the point is left of every edge.
      for (size_t k = 0; k < p.ndc.size(); ++k) {
        glm::dvec2 a = p.ndc[k], b = p.ndc[(k + 1) % p.ndc.size()];
        double cr = (b.x - a.x) * (ndc.y - a.y) - (b.y - a.y) * (ndc.x - a.x);
        EXPECT_GE(cr, -1e-9) << "slice at D = " << p.d;
      }
    }
  }
  EXPECT_GT(tested, 1000);
}

// With two bounds (cumulus: the terrain's and the clouds'), every pixel centre
// whose ray meets a slice plane inside either bound is inside that slice's
// polygon. The sections' screen-clipped vertices differ from the screen's
// edges by rounding only (x = -0.99999999999999967 and -0.99999999999999922
// on one edge); the convex hull once dropped a true corner there (it skipped
// turns below 1e-15, and the cross product scales with that difference), and
// 4 of 83 slabs were missing for the pixels toward the densest cloud.
TEST(ShaftSlicing, PolygonsHoldEveryPixelOfEachBoundsSection) {
  FrameSpec s = small(sample_scene("cumulus"), 96, 54);
  s.shaft_slices = 83;
  ShaftSlicing sl = shaft_slicing(s);
  ASSERT_EQ(sl.bounds.size(), 2u);
  std::vector<SlicePolygon> polys = shaft_slice_polygons(s, sl);
  ASSERT_FALSE(polys.empty());
  PixelRays pixel_ray(s);
  int tested = 0, outside = 0;
  for (const SlicePolygon& p : polys)
    for (uint32_t y = 0; y < s.height; ++y)
      for (uint32_t x = 0; x < s.width; ++x) {
        glm::dvec3 d = pixel_ray(x, y);
        double c = glm::dot(d, sl.normal);
        if (c <= 0) continue;
        glm::dvec3 rel = d * (p.d / c);
        bool in_bound = false;
        for (const Polytope& b : sl.bounds) {
          bool inside = true;
          for (const HalfSpace& h : joined_for_test(b, sl.view))
            if (glm::dot(glm::dvec3(h), rel) > h.w) inside = false;
          in_bound = in_bound || inside;
        }
        if (!in_bound) continue;
        ++tested;
        glm::dvec2 ndc(2.0 * (x + 0.5) / s.width - 1.0, 2.0 * (y + 0.5) / s.height - 1.0);
        bool inside = true;
        for (size_t k = 0; k < p.ndc.size(); ++k) {
          glm::dvec2 a = p.ndc[k], b = p.ndc[(k + 1) % p.ndc.size()];
          if ((b.x - a.x) * (ndc.y - a.y) - (b.y - a.y) * (ndc.x - a.x) < -1e-9) inside = false;
        }
        outside += !inside;
      }
  EXPECT_GT(tested, 10000);
  EXPECT_EQ(outside, 0) << "of " << tested << " pixel-slice pairs inside a bound";
}

}  // namespace
}  // namespace shafts
