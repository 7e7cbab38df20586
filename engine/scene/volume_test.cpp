// resample_volume (engine/scene/volume.h): what it keeps and what it refuses.
#include "engine/scene/volume.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace shafts {
namespace {

// A field that is linear in x inside the volume: trilinear sampling
// reproduces it exactly between the old voxel centres.
CloudVolume linear_in_x(uint32_t nx) {
  CloudVolume v;
  v.dims = {nx, 2, 2};
  v.density_scale = 0.5;
  v.unit_cube_to_world = glm::dmat4(3.0);
  v.density.resize(v.voxel_count());
  for (uint32_t z = 0; z < 2; ++z)
    for (uint32_t y = 0; y < 2; ++y)
      for (uint32_t x = 0; x < nx; ++x) v.density[(size_t(z) * 2 + y) * nx + x] = float(x + 1);
  return v;
}

TEST(SceneVolume, ResampleAtTheSameDimsIsTheIdentity) {
  CloudVolume v = linear_in_x(5);
  CloudVolume r = resample_volume(v, v.dims);
  EXPECT_EQ(r.density, v.density);
  EXPECT_EQ(r.unit_cube_to_world, v.unit_cube_to_world);
  EXPECT_EQ(r.voxel_type, VoxelType::kFloat32);
}

TEST(SceneVolume, ResampleKeepsALinearFieldAndTheBox) {
  CloudVolume v = linear_in_x(4);  // centres at x = 1/8, 3/8, 5/8, 7/8 hold 1..4
  CloudVolume r = resample_volume(v, {8, 4, 2});
  ASSERT_EQ(r.voxel_count(), 64u);
  // Inner new centres ((i + 0.5) / 8, i = 1..6) lie between old centres: the
  // line 4x + 0.5 exactly. The outermost fall between a voxel and the zero
  // border, as a GPU sampler with a transparent border would read them.
  for (uint32_t i = 1; i < 7; ++i)
    EXPECT_NEAR(r.voxel(i, 1, 1), 4.0 * (i + 0.5) / 8.0 + 0.5, 1e-6) << i;
  EXPECT_NEAR(r.voxel(0, 1, 1), 0.75, 1e-6);  // halfway to the border: (0 + 1.5) / 2
  // y was 2 voxels, now 4: the inner two (centres 3/8, 5/8) keep full density;
  // the outer two are a quarter of the way to the zero border.
  EXPECT_NEAR(r.voxel(3, 1, 0), r.voxel(3, 2, 0), 1e-6);
  EXPECT_NEAR(r.voxel(3, 0, 0), 0.75 * r.voxel(3, 1, 0), 1e-6);
  EXPECT_EQ(r.unit_cube_to_world, v.unit_cube_to_world);
}

TEST(SceneVolume, ResampleRefusesDimsBeyondTheLimits) {
  CloudVolume v = linear_in_x(2);
  EXPECT_THROW(resample_volume(v, {0, 4, 4}), std::invalid_argument);
  EXPECT_THROW(resample_volume(v, {4096, 4, 4}), std::invalid_argument);
}

}  // namespace
}  // namespace shafts
