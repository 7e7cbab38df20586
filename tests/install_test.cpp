// `cmake --install` makes a copy of shafts that runs without any source tree:
// installed into a temporary prefix (then moved, so no path of the install
// is assumed), run from an empty folder outside every source tree, it renders
// the default scene from its own share/shafts and runs `bench --quick`.
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/image_io.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs `cmd` in `cwd`; stdout and stderr go to `log`, returned with the exit code.
int run(const std::string& cmd, const fs::path& cwd, const fs::path& log) {
  int status = std::system(("cd " + q(cwd) + " && " + cmd + " >" + q(log) + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Install, AnInstalledCopyRendersAndBenchesWithoutASourceTree) {
  test::TempDir dir;
  const fs::path first = dir / "first-prefix", log = dir / "log";
  ASSERT_EQ(run(q(SHAFTS_CMAKE) + " --install " + q(SHAFTS_BUILD_DIR) + " --prefix " + q(first),
                dir.path, log),
            0)
      << slurp(log);
  // The GNU layout, and only the installed data (no link to a source tree).
  for (const char* f : {"bin/shafts", "share/shafts/scenes/valley.gltf",
                        "share/shafts/scenes/terrain.bin", "share/shafts/scenes/cumulus.gltf",
                        "share/shafts/scenes/cumulus.raw", "share/shafts/scenes/sweep.json",
                        "share/shafts/bench/plot.py", "share/shafts/engine/app/contact_sheet.py"})
    EXPECT_TRUE(fs::is_regular_file(first / f)) << f;
#ifdef SHAFTS_HAVE_VIEWER
  EXPECT_TRUE(fs::is_regular_file(first / "share/shafts/glsl/shared_types.h"));
#endif
  EXPECT_FALSE(fs::exists(first / "bin/shafts-source-tree"));

  // Moved: nothing of the install's own path is kept in it.
  const fs::path prefix = dir / "moved" / "prefix", work = dir / "work";
  fs::create_directories(prefix.parent_path());
  fs::rename(first, prefix);
  fs::create_directories(work);
  // Outside every source tree: no folder above the work folder or the
  // prefix has the default scene, so only share/shafts can provide it.
  for (fs::path d : {work, prefix / "bin"}) {
    for (; !d.empty(); d = d.parent_path()) {
      ASSERT_FALSE(fs::exists(d / "scenes" / "valley.gltf")) << d;
      if (d == d.root_path()) break;
    }
  }
  const std::string shafts = "SHAFTS_VALIDATE=1 " + q(prefix / "bin" / "shafts");

  // The default scene, the same image as the source tree's valley.
  ASSERT_EQ(run(shafts + " render -o default.exr --width 48 --height 27", work, log), 0)
      << slurp(log);
  EXPECT_EQ(slurp(log), "");  // no "rendering the built-in sky"
  const fs::path valley = fs::path(SHAFTS_SOURCE_DIR) / "scenes" / "valley.gltf";
  ASSERT_EQ(run(q(SHAFTS_BINARY) + " render " + q(valley) + " -o " + q(dir / "valley.exr") +
                    " --width 48 --height 27",
                work, log),
            0)
      << slurp(log);
  EXPECT_EQ(read_exr(work / "default.exr").rgba, read_exr(dir / "valley.exr").rgba);

  // bench --quick (as tests/bench_test.cpp runs it, cut to the shafts-free
  // frame to stay short): its sample scene and bench/plot.py from share/shafts.
  ASSERT_EQ(run(shafts + " bench --quick --methods none --frames 1 --reference-steps 16 --out out",
                work, log),
            0)
      << slurp(log);
  for (const char* f : {"results.md", "results.csv", "results.json"})
    EXPECT_TRUE(fs::is_regular_file(work / "out" / f)) << f;
  nlohmann::json js = nlohmann::json::parse(slurp(work / "out" / "results.json"));
  ASSERT_TRUE(js.contains("configurations"));
  ASSERT_FALSE(js["configurations"].empty());
  EXPECT_EQ(js["configurations"][0]["scene"], "valley") << js["configurations"][0].dump();
  // The plot, where python3 with matplotlib is there to draw it (the bench
  // tries `python3`, then Debian's /usr/bin/python3).
  if (std::system("{ python3 -c 'import matplotlib' || /usr/bin/python3 -c 'import matplotlib'; } "
                  ">/dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::is_regular_file(work / "out" / "error_vs_time.png")) << slurp(log);
  }

  // A batch's summary, its contact sheet drawn by the installed
  // engine/app/contact_sheet.py (the work folder has none).
  ASSERT_EQ(run(shafts + " batch " + q(prefix / "share/shafts/scenes/sky.gltf") +
                    " -o sheet --width 16 --height 9 --summary",
                work, log),
            0)
      << slurp(log);
  for (const char* f : {"summary.csv", "summary.json"})
    EXPECT_TRUE(fs::is_regular_file(work / "sheet" / f)) << f;
  if (std::system("{ python3 -c 'import matplotlib' || /usr/bin/python3 -c 'import matplotlib'; } "
                  ">/dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::is_regular_file(work / "sheet" / "contact_sheet.png")) << slurp(log);
  }
}

}  // namespace
}  // namespace shafts
