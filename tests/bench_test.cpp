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

// With no slice method (`--methods none`: only the frame without shafts),
// the paper's fps table says so instead of printing rows of dashes.
TEST(Bench, FpsTableWithoutASliceMethodSaysSo) {
  test::TempDir dir;
  std::string cmd = "'" + std::string(SHAFTS_BINARY) + "' bench --quick --methods none --only '" +
                    std::string(SHAFTS_SOURCE_DIR) + "/scenes/sky.gltf' --out '" +
                    (dir / "out").string() + "' >'" + (dir / "log").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "out" / "results.md");
  std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t table = md.find("## Frames per second against slice count");
  ASSERT_NE(table, std::string::npos) << md;
  size_t next = md.find("\n## ", table + 1);
  std::string section = md.substr(table, next - table);
  EXPECT_NE(section.find("(no slice method in this run: `--methods`)"), std::string::npos)
      << section;
  EXPECT_EQ(section.find("| sky |"), std::string::npos) << section;
}

}  // namespace
}  // namespace shafts
