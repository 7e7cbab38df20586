// The clouds' slicing geometry (passes/cloud_slicing.h) on the CPU.
#include "passes/cloud_slicing.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/cloud_scenes.h"

namespace shafts {
namespace {

using test::blob_volume;
using test::scene_with;
using test::spec_for;
using test::View;

TEST(CloudSlicing, FollowsTheSunSideAndNeverDegenerates) {
  const auto cloudy = scene_with(blob_volume(1.0));
  for (int side : {+1, -1}) {
    View v{"", side > 0 ? glm::dvec3(0, 400, 0) : glm::dvec3(0, 3800, 0), 0, 0, side};
    FrameSpec s = spec_for(v, cloudy, 83);
    CloudSlicing sl = cloud_slicing(s);
    EXPECT_EQ(sl.back_to_front, side > 0);
    // s = l when the sun is exactly ahead (l = v) or behind (l = -v).
    EXPECT_NEAR(glm::length(sl.normal - glm::normalize(s.sun_direction)), 0.0, 1e-9);
    EXPECT_GT(sl.spacing, 0.0);
    EXPECT_NEAR(sl.light_path, sl.spacing, 1e-9);
  }
  // Sun at right angles to the view: 45 degrees to both.
  FrameSpec s = spec_for(View{"", {0, 400, 0}, 0, 0, 0}, cloudy, 83);
  const glm::dvec3 side = glm::normalize(glm::cross(s.camera.forward, s.camera.up));
  s.sun_direction = side;
  CloudSlicing sl = cloud_slicing(s);
  EXPECT_NEAR(glm::dot(sl.normal, side), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(glm::dot(sl.normal, s.camera.forward), std::sqrt(0.5), 1e-9);
}

TEST(CloudSlicing, OccupiedBoxIsTheNonZeroVoxelsWidenedByOne) {
  CloudVolume v;
  v.dims = {8, 4, 8};
  v.density.assign(v.voxel_count(), 0.f);
  // One voxel at (2, 1, 5): trilinear filtering spreads it over one voxel
  // either side of its centre, (i - 0.5) / n .. (i + 1.5) / n on each axis.
  v.density[(size_t(5) * v.dims.y + 1) * v.dims.x + 2] = 1.f;
  const CloudBox b = occupied_unit_box(v);
  EXPECT_NEAR(b.lo.x, 1.5 / 8, 1e-12);
  EXPECT_NEAR(b.hi.x, 3.5 / 8, 1e-12);
  EXPECT_NEAR(b.lo.y, 0.5 / 4, 1e-12);
  EXPECT_NEAR(b.hi.y, 2.5 / 4, 1e-12);
  EXPECT_NEAR(b.lo.z, 4.5 / 8, 1e-12);
  EXPECT_NEAR(b.hi.z, 6.5 / 8, 1e-12);
  // Nothing above zero: the whole cube.
  std::fill(v.density.begin(), v.density.end(), 0.f);
  const CloudBox all = occupied_unit_box(v);
  EXPECT_EQ(all.lo, glm::dvec3(0.0));
  EXPECT_EQ(all.hi, glm::dvec3(1.0));
}

TEST(CloudSlicing, ScreenRectangleHoldsEveryCornerOfTheBox) {
  const FrameSpec s = spec_for(View{"", {0, 400, 0}, 30, 20, 0}, scene_with(blob_volume(1.0)), 83);
  const std::array<uint32_t, 4> r = cloud_screen_rect(s);
  const glm::dmat4 vp = view_projection(s);
  for (const glm::dvec3& c : cloud_box_rel(s)) {
    const glm::dvec4 clip = vp * glm::dvec4(c, 1.0);
    const double x = (clip.x / clip.w * 0.5 + 0.5) * s.width;
    const double y = (clip.y / clip.w * 0.5 + 0.5) * s.height;
    EXPECT_GE(x, double(r[0]));
    EXPECT_LE(x, double(r[0] + r[2]));
    EXPECT_GE(y, double(r[1]));
    EXPECT_LE(y, double(r[1] + r[3]));
  }
  EXPECT_LT(r[2] * r[3], s.width * s.height);  // the blob does not fill the view
}

}  // namespace
}  // namespace shafts
