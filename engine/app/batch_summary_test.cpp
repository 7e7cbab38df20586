// The summary of a batch folder, from hand-written records: which files count,
// which settings become columns, one row per image whatever the folder holds.
#include "engine/app/batch_summary.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

namespace shafts {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Folder {
  fs::path path =
      fs::temp_directory_path() / ("shafts-summary-" + std::to_string(std::random_device{}()) +
                                   std::to_string(std::random_device{}()));
  Folder() { fs::create_directories(path); }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  void put(const std::string& file, const json& j) const {
    std::ofstream(path / file) << j.dump(2);
  }
};

json rendered(const std::string& name, double altitude, const std::string& time) {
  return {
      {"name", name},
      {"scene", "sky.gltf"},
      {"settings", {{"sun_altitude", altitude}, {"width", 16}, {"height", 9}}},
      {"frame", {{"width", 16}, {"sun", {{"altitude_deg", altitude}}}}},
      {"pass_ms", json::array({{{"pass", "sky"}, {"ms", 0.5}}, {{"pass", "sky"}, {"ms", 0.25}}})},
      {"gpu_ms", 0.75},
      {"wall_ms", 2.0},
      {"device", {{"name", "llvmpipe"}, {"driver", "llvmpipe"}}},
      {"commit", "abc"},
      {"time", time},
      {"files", {{"exr", name + ".exr"}, {"png", name + ".png"}}}};
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

TEST(BatchSummary, OneRowPerImageItsLatestRecordAndOnlyTheSettingsThatVary) {
  Folder f;
  f.put("sky_alt5_16x9.json", rendered("sky_alt5_16x9", 5, "2026-01-01T00:00:00Z"));
  f.put("sky_alt20_16x9.json", rendered("sky_alt20_16x9", 20, "2026-01-01T00:00:00Z"));
  // Failed after it rendered once: the failure is the later record.
  f.put("sky_alt9_16x9.json", rendered("sky_alt9_16x9", 9, "2026-01-01T00:00:00Z"));
  f.put("sky_alt9_16x9.failed.json",
        {{"name", "sky_alt9_16x9"},
         {"scene", "sky.gltf"},
         {"settings", {{"sun_altitude", 9}, {"width", 16}, {"height", 9}}},
         {"error", "sky.gltf: buffers[0]: \"a\", b"},
         {"commit", "abc"},
         {"time", "2026-01-01T00:00:01Z"}});
  // Not records of their own name, or not records: left out.
  f.put("copy.json", rendered("sky_alt5_16x9", 5, "2026-01-02T00:00:00Z"));
  f.put("manifest.json", {{"scenes", {"sky.gltf"}}});
  f.put("summary.json", {{"name", "summary"}, {"settings", json::object()}});

  BatchSummary s = read_batch_summary(f.path);
  EXPECT_EQ(s.keys, std::vector<std::string>{"sun_altitude"});
  ASSERT_EQ(s.rows.size(), 3u);
  EXPECT_EQ(s.rendered, 2u);
  EXPECT_EQ(s.failed, 1u);
  std::vector<std::string> csv = lines(summary_csv(s));
  ASSERT_EQ(csv.size(), 4u);
  EXPECT_EQ(csv[0].rfind("name,status,scene,sun_altitude,wall_ms,gpu_ms,gpu_ms.sky,"
                         "frame.sun.altitude_deg,frame.width,device,driver,commit,error",
                         0),
            0u)
      << csv[0];
  // Rows by number, whole numbers without ".0", a pass run twice summed, the
  // error quoted as CSV quotes.
  EXPECT_EQ(csv[1], "sky_alt5_16x9,rendered,sky.gltf,5,2,0.75,0.75,5,16,llvmpipe,llvmpipe,abc,");
  EXPECT_EQ(csv[2],
            "sky_alt9_16x9,failed,sky.gltf,9,,,,,,,,abc,\"sky.gltf: buffers[0]: \"\"a\"\", b\"");
  EXPECT_EQ(csv[3].rfind("sky_alt20_16x9,rendered,", 0), 0u);
  json j = summary_json(s);
  EXPECT_EQ(j["images"][1]["status"], "failed");
  EXPECT_EQ(j["images"][1]["error"], "sky.gltf: buffers[0]: \"a\", b");
  EXPECT_EQ(j["images"][0]["files"]["png"], "sky_alt5_16x9.png");
}

TEST(BatchSummary, AnOutcomeReplacesTheOtherRecord) {
  Folder f;
  f.put("a.json", rendered("a", 5, "2026-01-01T00:00:00Z"));
  ASSERT_EQ(record_outcome(f.path, {"a", "sky.gltf", "", {{"sun_altitude", 5}}, "bad\nthing"}), "");
  EXPECT_FALSE(fs::exists(f.path / "a.json"));
  std::ifstream in(f.path / "a.failed.json");
  json failed = json::parse(in);
  EXPECT_EQ(failed["error"], "bad; thing");
  EXPECT_EQ(failed["settings"], json({{"sun_altitude", 5}}));
  ASSERT_EQ(record_outcome(f.path, {"a", "sky.gltf", "", {{"sun_altitude", 5}}, ""}), "");
  EXPECT_FALSE(fs::exists(f.path / "a.failed.json"));
  EXPECT_THROW(read_batch_summary(f.path / "none"), std::runtime_error);
}

}  // namespace
}  // namespace shafts
