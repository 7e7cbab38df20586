// `shafts bench --quick` runs in the test suite so the harness keeps working
// (issue 6). It measures and never fails on speed: this checks only that it
// runs and writes well-formed results.
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

TEST(Bench, QuickRunWritesTablesAndJson) {
  test::TempDir dir;
  std::string cmd = "'" + std::string(SHAFTS_BINARY) + "' bench --quick --out '" +
                    (dir / "out").string() + "' '" + std::string(SHAFTS_SOURCE_DIR) +
                    "/scenes/valley.gltf' >'" + (dir / "log").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (const char* f : {"results.md", "results.csv", "results.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  nlohmann::json js = nlohmann::json::parse(std::ifstream(dir / "out" / "results.json"));
  ASSERT_TRUE(js.contains("configurations"));
  std::set<std::string> methods;
  for (const auto& c : js["configurations"]) {
    methods.insert(c["method"].get<std::string>());
    EXPECT_GT(c["wall_ms"]["median"].get<double>(), 0.0);
    double err = c["errors"]["rel_rmse"].get<double>();
    EXPECT_TRUE(std::isfinite(err));
  }
  EXPECT_EQ(methods,
            (std::set<std::string>{"none", "subtract", "subtract32", "fullvolume", "raymarch"}));
}

}  // namespace
}  // namespace shafts
