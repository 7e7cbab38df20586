// `shafts bench --quick` runs in the test suite so the harness keeps working.
// It measures and never fails on speed: this checks only that it
// runs and writes well-formed results.
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <utility>

#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

// A format sweep and the cull-mask sweep: each configuration whose frame has
// the image runs as declared and at each swept format, each subtract
// configuration culled and unculled; the others once.
TEST(Bench, SweepsFormatOverridesAndTheCullMask) {
  test::TempDir dir;
  std::string cmd = "'" + std::string(SHAFTS_BINARY) +
                    "' bench --quick --only --frames 1 --methods subtract,raymarch --slices 16 "
                    "--steps 16 --image-format-sweep shafts_shielded=R32G32B32A32_SFLOAT "
                    "--shaft-culling on,off --out '" +
                    (dir / "out").string() + "' '" + std::string(SHAFTS_SOURCE_DIR) +
                    "/scenes/valley.gltf' >'" + (dir / "log").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  nlohmann::json js = nlohmann::json::parse(std::ifstream(dir / "out" / "results.json"));
  std::multiset<std::string> seen;
  for (const auto& c : js["configurations"])
    seen.insert(c["method"].get<std::string>() + " " +
                c["image_format_override"].get<std::string>() + " " +
                (c["shaft_culling"].get<bool>() ? "culled" : "unculled"));
  EXPECT_EQ(seen, (std::multiset<std::string>{
                      "none  culled", "raymarch  culled", "subtract  culled", "subtract  unculled",
                      "subtract shafts_shielded=R32G32B32A32_SFLOAT culled",
                      "subtract shafts_shielded=R32G32B32A32_SFLOAT unculled"}));
}

void expect_floors(const nlohmann::json& js);

TEST(Bench, QuickRunWritesTablesAndJson) {
  test::TempDir dir;
  std::string cmd = "'" + std::string(SHAFTS_BINARY) + "' bench --quick --floors --out '" +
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
  EXPECT_EQ(methods, (std::set<std::string>{"none", "subtract", "subtract32", "fullvolume",
                                            "raymarch", "froxel", "epipolar"}));

  std::ifstream in(dir / "out" / "results.md");
  std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // A device without timestamps (or with them masked: SHAFTS_DEVICE_WITHOUT)
  // has no floors, GPU times or counts, and the report says so.
  const std::unique_ptr<Device> device = create_device({});
  const bool timestamps = has_capability(*device, Capability::Timestamps);
  const bool statistics = timestamps && device->pipeline_statistics;
  if (!timestamps) {
    EXPECT_FALSE(js.contains("floors"));
    EXPECT_NE(js["device"].get<std::string>().find("no GPU times, floors or counts"),
              std::string::npos)
        << js["device"];
    EXPECT_NE(md.find("(no GPU times: the device has no timestamps)"), std::string::npos);
    EXPECT_NE(md.find("(not counted: the device has no pipeline-statistics"), std::string::npos);
  } else {
    expect_floors(js);
    EXPECT_NE(md.find("## This device's floors"), std::string::npos);
  }
  // The counters: the terrain shades fragments in every configuration; the
  // slice methods' slices shade some and at most as many contribute; the
  // frame without shafts has no slices; each counted pass has a floor.
  for (const auto& c : js["configurations"]) {
    const std::string label = c["method"].get<std::string>() + " " + c["n"].dump();
    const int64_t shaded = c["slice_fragments"]["shaded"].get<int64_t>();
    const int64_t contributing = c["slice_fragments"]["contributing"].get<int64_t>();
    if (!statistics) {
      EXPECT_EQ(c["terrain_fragments_shaded"].get<int64_t>(), -1) << label;
      EXPECT_EQ(shaded, -1) << label;
      continue;
    }
    EXPECT_GT(c["terrain_fragments_shaded"].get<int64_t>(), 0) << label;
    if (c["method"] == "none" || c["method"] == "raymarch" || c["method"] == "froxel" ||
        c["method"] == "epipolar") {
      EXPECT_EQ(shaded, -1) << label;
    } else {
      EXPECT_GT(shaded, 0) << label;
      EXPECT_GE(contributing, 0) << label;
      EXPECT_LE(contributing, shaded) << label;
    }
    for (const auto& [pass, k] : c["counters"].items())
      EXPECT_TRUE(k.contains("floor_ms")) << label << " " << pass;
  }
  // Goals: --quick is not 640x480, so those defined there are not measured,
  // and say why rather than give a number.
  ASSERT_TRUE(js.contains("goals"));
  EXPECT_GE(js["goals"].size(), 5u);
  for (const auto& g : js["goals"])
    if (g.contains("measured"))
      EXPECT_NE(g["why"].get<std::string>(), "") << g.dump();
    else
      EXPECT_TRUE(g.contains("met")) << g.dump();
  EXPECT_NE(md.find("## Goals"), std::string::npos);
  EXPECT_NE(md.find("not measured in this run (the goals are at 640x480"), std::string::npos);
}

// --floors: every floor measured, per unit, from counted units.
void expect_floors(const nlohmann::json& js) {
  ASSERT_TRUE(js.contains("floors"));
  EXPECT_EQ(js["floors"].size(), 6u);
  for (const auto& [name, f] : js["floors"].items()) {
    EXPECT_TRUE(f["units_counted"].get<bool>()) << name;
    EXPECT_GT(f["units"].get<int64_t>(), 0) << name;
    EXPECT_GT(f["ns_per_unit"]["median"].get<double>(), 0.0) << name;
    // Passes with a fragment shader count its invocations; the depth-only
    // depth fill counts them where the driver does (Mesa 22), else the
    // samples it writes (Mesa 25 runs and counts no shader there).
    const std::string as = f["counted_as"].get<std::string>();
    if (name == "triangles")
      EXPECT_EQ(as, "triangles");
    else if (name == "depth fill")
      EXPECT_TRUE(as == "fragments shaded" || as == "fragments written") << as;
    else
      EXPECT_EQ(as, "fragments shaded") << name;
  }
  // 160x120: a full-screen floor shades every pixel, and on lavapipe the
  // 4x4 blocks on the two edges its clipper makes inside the screen twice
  // (DeviceTest.GpuTimerCountsFragmentsOfGraphicsPasses has the bound).
  const int64_t fill = js["floors"]["fill"]["units"].get<int64_t>();
  EXPECT_GE(fill, 160 * 120);
  EXPECT_LE(fill, 160 * 120 + 2 * 16 * (160 / 4 + 120 / 4));
  EXPECT_EQ(js["floors"]["blend"]["units"].get<int64_t>(), 8 * fill);
  // Depth fill: 8 full-screen layers under the test ALWAYS, so every pixel
  // of each is written, and at most as many counted as the fill shades.
  const int64_t depth_fill = js["floors"]["depth fill"]["units"].get<int64_t>();
  EXPECT_GE(depth_fill, 8 * 160 * 120);
  EXPECT_LE(depth_fill, 8 * fill);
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

// --shaft-scale sweeps the subtract methods' slice resolution: each reduced
// configuration gets its row, its pass and its error against the same
// configuration at full scale; the ray march stays at full resolution.
// With both slab offsets measured, the full-resolution goals are stated for
// each: the paper's midpoints and render's default interleaved offsets.
TEST(Bench, GoalsForEachSlabOffsetsSetting) {
  test::TempDir dir;
  std::string cmd = "'" + std::string(SHAFTS_BINARY) +
                    "' bench --quick --only --methods subtract --slices 54 --frames 1 "
                    "--slice-offsets midpoint,interleaved --out '" +
                    (dir / "out").string() + "' '" + std::string(SHAFTS_SOURCE_DIR) +
                    "/scenes/valley.gltf' >'" + (dir / "log").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "out" / "results.md");
  std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* offsets : {"the paper's midpoints", "interleaved offsets, render's default"})
    EXPECT_NE(md.find("- valley, subtract n = 54 (the paper's constant density, " +
                      std::string(offsets) + "): not measured in this run"),
              std::string::npos)
        << offsets << "\n"
        << md;
}

TEST(Bench, ShaftScaleSweepsTheSubtractMethods) {
  test::TempDir dir;
  std::string cmd = "'" + std::string(SHAFTS_BINARY) +
                    "' bench --quick --only --methods subtract,raymarch --slices 16 --steps 16 "
                    "--frames 1 --shaft-scale 1,0.5 --out '" +
                    (dir / "out").string() + "' '" + std::string(SHAFTS_SOURCE_DIR) +
                    "/scenes/valley.gltf' >'" + (dir / "log").string() + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  nlohmann::json js = nlohmann::json::parse(std::ifstream(dir / "out" / "results.json"));
  std::multiset<std::pair<std::string, double>> rows;
  for (const auto& c : js["configurations"]) {
    double scale = c["shaft_scale"].get<double>();
    rows.insert({c["method"].get<std::string>(), scale});
    EXPECT_EQ(c.contains("errors_against_full_scale"), scale < 1.0) << c.dump();
    if (scale < 1.0) {
      // The pass by its time, where the device has timestamps (SHAFTS_DEVICE_WITHOUT).
      if (!(environment_capability_mask() & capability_bit(Capability::Timestamps))) {
        EXPECT_TRUE(c["passes"].contains("shafts_upsample")) << c.dump();
      }
      double e = c["errors_against_full_scale"]["rel_rmse"].get<double>();
      EXPECT_TRUE(e > 0 && e < 0.2) << e;
    }
  }
  EXPECT_EQ(rows, (std::multiset<std::pair<std::string, double>>{
                      {"none", 1.0}, {"subtract", 1.0}, {"subtract", 0.5}, {"raymarch", 1.0}}));
  std::ifstream in(dir / "out" / "results.md");
  std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| valley | subtract n=16 scale=0.5 |"), std::string::npos) << md;
  EXPECT_NE(md.find("## Reduced-resolution shafts against full resolution"), std::string::npos);
}

}  // namespace
}  // namespace shafts
