// The camera's scattering volume (passes/scatter_volume.h) on the CPU: where
// its last depth slice lies.
#include "passes/scatter_volume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "engine/app/stability.h"
#include "tests/sample_scenes.h"

namespace shafts {
namespace {

// The terrain's aerial perspective is read from the volume, so its reach
// must be the same whatever the shafts method, or two methods' frames differ
// in the terrain itself. The stability case from 200 km is one where the
// subtract methods' shielded bound reaches beyond the terrain's farthest
// corner (466 km against 456 km), as the check below asserts first.
TEST(ScatterVolume, FarIsTheSameForEveryShaftsMethod) {
  const std::string name = "camera at 200 km looking at the terrain and the limb";
  std::vector<StabilityCase> cases = stability_cases();
  auto k = std::find_if(cases.begin(), cases.end(),
                        [&](const StabilityCase& c) { return c.name == name; });
  ASSERT_NE(k, cases.end());
  FrameSpec base = test::small(test::sample_scene("valley"), 64, 36);
  k->modify(base);
  FrameSpec subtract = base;
  subtract.shaft_method = ShaftMethod::Subtract;
  const ShaftSlicing slicing = shaft_slicing(subtract);
  const double far = scatter_volume_far(subtract, slicing);
  // The case's bound reaches beyond the terrain's farthest corner (what
  // makes it a test of this).
  const Box3& box = base.scene->terrain->mesh.bounds;
  double corner = 0;
  for (int i = 0; i < 8; ++i)
    corner = std::max(
        corner, glm::length(glm::dvec3((i & 1) ? box.hi.x : box.lo.x, (i & 2) ? box.hi.y : box.lo.y,
                                       (i & 4) ? box.hi.z : box.lo.z) -
                            base.camera.position));
  ASSERT_GT(slicing.shielded_farthest(), 1.01 * corner);
  for (ShaftMethod m : {ShaftMethod::None, ShaftMethod::Subtract32, ShaftMethod::SubtractInPlace,
                        ShaftMethod::FullVolume, ShaftMethod::RayMarch, ShaftMethod::Froxel,
                        ShaftMethod::Epipolar}) {
    FrameSpec s = base;
    s.shaft_method = m;
    EXPECT_EQ(scatter_volume_far(s, shaft_slicing(s)), far) << shaft_method_name(m);
  }
  EXPECT_GE(far, slicing.shielded_farthest());
}

}  // namespace
}  // namespace shafts
