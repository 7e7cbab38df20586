// The stability suite (issue 7 §1, engine/stability.h): every case, every
// shafts method: finite, non-negative, validation clean, and within the
// case's stated error bound against the ray-marched reference. The slow cases
// (4096x4096) run only in `shafts stability --all`.
#include "engine/stability.h"

#include <algorithm>

#include "engine/renderer.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

class Stability : public test::GpuTest, public ::testing::WithParamInterface<size_t> {};

TEST_P(Stability, EveryMethodStaysFiniteNonNegativeCleanAndNearTheReference) {
  StabilityCase c = stability_cases().at(GetParam());
  if (c.slow) GTEST_SKIP() << c.name << " runs in `shafts stability --all`";
  Renderer r(validated());
  for (const StabilityResult& res :
       run_stability_case(r, c, std::string(SHAFTS_SOURCE_DIR) + "/scenes")) {
    if (!res.error.empty()) {
      std::cout << c.name << ": refused: " << res.error << "\n";
      continue;
    }
    EXPECT_TRUE(res.finite) << c.name << " / " << res.method;
    EXPECT_TRUE(res.non_negative) << c.name << " / " << res.method;
    EXPECT_EQ(res.validation_messages, 0) << c.name << " / " << res.method;
    bool known = std::find(c.known_over_bound.begin(), c.known_over_bound.end(), res.method) !=
                 c.known_over_bound.end();
    if (known) {
      // Listed as over the bound (engine/stability.cpp says why): still over,
      // or the entry must go.
      EXPECT_GT(res.rel_rmse, c.bound)
          << c.name << " / " << res.method
          << " is now within the bound: remove it from known_over_bound";
      std::cout << "KNOWN DEFECT " << c.name << " / " << res.method << ": " << c.known_reason
                << "\n";
    } else {
      EXPECT_LE(res.rel_rmse, c.bound) << c.name << " / " << res.method;
    }
    std::cout << c.name << " / " << res.method << ": rel. RMSE " << res.rel_rmse << ", "
              << res.wall_ms << " ms\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, Stability, ::testing::Range<size_t>(0, stability_cases().size()));

TEST(StabilityRefusal, CameraUnderTheTerrainIsRefusedWithAReason) {
  FrameSpec s = spec_from_scene(std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf")));
  s.camera.position.y = -50;
  std::string p = frame_spec_problem(s);
  EXPECT_NE(p.find("below the ground sphere"), std::string::npos) << p;
  s.camera.position.y = 10;  // above the ground sphere, but the valley floor is higher
  p = frame_spec_problem(s);
  EXPECT_NE(p.find("under the terrain surface"), std::string::npos) << p;
}

}  // namespace
}  // namespace shafts
