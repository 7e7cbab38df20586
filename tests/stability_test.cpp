// The stability suite (engine/app/stability.h): every case, every
// shafts method: finite, non-negative, validation clean, and within the
// case's stated error bound against the ray-marched reference. The slow cases
// (4096x4096) run only in `shafts stability --all`.
#include "engine/app/stability.h"

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "engine/frame/renderer.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;

class Stability : public test::GpuTest, public ::testing::WithParamInterface<size_t> {};

// Relative RMSE against the frame without the shafts pass that counts as
// "the same within rounding" when nothing is shielded: the images are stored
// in RGBA16F (half an ulp is 2^-11 = 4.9e-4 relative).
constexpr double kUnshadowedRounding = 1e-3;

TEST_P(Stability, EveryMethodStaysFiniteNonNegativeCleanAndNearTheReference) {
  StabilityCase c = stability_cases().at(GetParam());
  if (c.slow) GTEST_SKIP() << c.name << " runs in `shafts stability --all`";
  Renderer r(validated());
  for (const StabilityResult& res :
       run_stability_case(r, c, std::string(SHAFTS_SOURCE_DIR) + "/scenes")) {
    EXPECT_EQ(res.case_problem, "") << c.name << " is not what its name says";
    if (!res.case_problem.empty()) continue;
    if (!res.error.empty()) {
      std::cout << c.name << ": refused: " << res.error << "\n";
      continue;
    }
    const double bound = c.bounds.of(res.method);
    ASSERT_TRUE(std::isfinite(bound)) << c.name << " states no bound for " << res.method;
    EXPECT_TRUE(res.finite) << c.name << " / " << res.method;
    EXPECT_TRUE(res.non_negative) << c.name << " / " << res.method;
    EXPECT_EQ(res.validation_messages, 0) << c.name << " / " << res.method;
    // Every case has an occluder (terrain or clouds): the method ran.
    EXPECT_TRUE(res.shafts) << c.name << " / " << res.method << ": no shafts pass";
    bool known = std::find(c.known_over_bound.begin(), c.known_over_bound.end(), res.method) !=
                 c.known_over_bound.end();
    if (known) {
      // Listed as over the bound (engine/app/stability_cases.json says why): still over,
      // or the entry must go.
      EXPECT_GT(res.rel_rmse, bound) << c.name << " / " << res.method
                                     << " is now within the bound: remove it from known_over_bound";
      std::cout << "KNOWN DEFECT " << c.name << " / " << res.method << ": " << c.known_reason
                << "\n";
    } else {
      EXPECT_LE(res.rel_rmse, bound) << c.name << " / " << res.method;
    }
    if (c.empty_shielded_volume) {
      if (res.method == "subtract" || res.method == "subtract32") {
        EXPECT_EQ(res.slices, 0u) << c.name << " / " << res.method;
        EXPECT_EQ(res.coverage, 0.0) << c.name << " / " << res.method;
      }
      // fullvolume cannot match: it replaces the whole unshadowed
      // in-scattering with its own slices' sum (passes/shafts_fullvolume.h),
      // so it differs by its discretisation error even with nothing
      // shielded; its error against the reference is bounded above.
      if (res.method != "fullvolume") {
        EXPECT_LE(res.rel_diff_unshadowed, kUnshadowedRounding)
            << c.name << " / " << res.method << " differs from the frame without shafts";
      }
      std::cout << c.name << " / " << res.method << ": vs no shafts " << res.rel_diff_unshadowed
                << ", coverage " << res.coverage << ", " << res.slices << " slices\n";
    }
    std::cout << c.name << " / " << res.method << ": rel. RMSE " << res.rel_rmse << ", max error "
              << res.max_rel_error << " (bound " << bound << "), " << res.wall_ms << " ms\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, Stability, ::testing::Range<size_t>(0, stability_cases().size()));

// README's Stability section states how many cases there are.
TEST(StabilityReadme, StatesTheNumberOfCases) {
  std::ifstream in(std::string(SHAFTS_SOURCE_DIR) + "/README.md");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string phrase =
      "renders the " + std::to_string(stability_cases().size()) + " stiff\nand extreme cases";
  EXPECT_NE(text.find(phrase), std::string::npos) << "README.md should say: " << phrase;
}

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

// `shafts stability --case TEXT`: only the cases whose name contains TEXT,
// said in the table's header; a TEXT that names no case is a usage error
// (exit 2, one line) before any device is made.
TEST(StabilityCommand, CaseSelectsByNameAndANameOfNoCaseIsAUsageError) {
  test::TempDir dir;
  const fs::path md = dir / "s.md";
  auto run = [&](const std::string& args) {
    std::string cmd = "cd '" + std::string(SHAFTS_SOURCE_DIR) + "' && '" +
                      std::string(SHAFTS_BINARY) + "' stability " + args + " >'" +
                      (dir / "out").string() + "' 2>'" + (dir / "err").string() + "'";
    int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  ASSERT_EQ(run("--case 'sun altitude 90' --out '" + md.string() + "'"), 0) << slurp(dir / "err");
  const std::string table = slurp(md);
  EXPECT_NE(table.find("only those named with \"sun altitude 90\""), std::string::npos);
  for (const char* m : {"subtract", "subtract32", "fullvolume", "raymarch"})
    EXPECT_NE(table.find(std::string("| sun altitude 90.0 deg | ") + m + " | yes | yes | 0 |"),
              std::string::npos)
        << m << "\n"
        << table;
  EXPECT_EQ(table.find("sun altitude 45"), std::string::npos) << table;
  EXPECT_EQ(table.find("| camera"), std::string::npos) << table;

  const fs::path none = dir / "none.md";
  EXPECT_EQ(run("--case 'no such case' --out '" + none.string() + "'"), 2);
  EXPECT_EQ(slurp(dir / "err"),
            "shafts stability: --case: no case's name contains 'no such case'\n");
  EXPECT_FALSE(fs::exists(none));
}

}  // namespace
}  // namespace shafts
