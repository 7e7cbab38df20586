// The stability suite's cases file (engine/app/stability_cases.json) and its
// reader, load_stability_cases: the project's own file reads, a good file
// gives the cases it states, and each kind of mistake in a file is refused
// with a message naming the file, the case and the field.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <set>

#include "engine/app/stability.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A case as the file states it, with every bound.
json good_case(const std::string& name) {
  json bounds;
  for (const char* family : {"subtract", "fullvolume", "raymarch", "froxel", "epipolar"})
    bounds[family] = {{"bound", 0.01}, {"reason", "measured 0.005; 2x margin"}};
  return {{"name", name},
          {"scene", "valley.gltf"},
          {"setup", "slices"},
          {"value", 7},
          {"bounds", bounds}};
}

json good_file() {
  json second = good_case("sun high");
  second["setup"] = "sun altitude";
  second["value"] = 45.0;
  second["slow"] = true;
  second["empty_shielded_volume"] = true;
  second["bounds"]["subtract32"] = {{"bound", 0.02}, {"reason", "fp32 sums: measured 0.013"}};
  second["known_over_bound"] = {{"methods", {"froxel"}}, {"reason", "the grid's leak"}};
  second["shafts_effect"] = 0.1;
  second["notes"] = "a note";
  return {{"about", "cases"},
          {"family_notes", {{"froxel", "why its bounds"}}},
          {"cases", {good_case("seven slices"), second}}};
}

class StabilityCasesFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("shafts-stability-cases-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& text) {
    const fs::path file = dir_ / "cases.json";
    std::ofstream(file) << text;
    return file;
  }
  // The message load_stability_cases refuses `j` with ("" if it reads it).
  std::string refusal(const json& j) { return refusal_of_text(j.dump(2)); }
  std::string refusal_of_text(const std::string& text) {
    const fs::path file = write(text);
    try {
      load_stability_cases(file);
    } catch (const std::runtime_error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(file.string() + ": ", 0), 0u) << "names the file: " << message;
      return message;
    }
    return "";
  }
  fs::path dir_;
};

TEST(StabilityCases, TheProjectsFileReadsWithEveryBoundStatedAndUniqueNames) {
  const std::vector<StabilityCase> cases = stability_cases();
  ASSERT_FALSE(cases.empty());
  EXPECT_EQ(cases.size(),
            load_stability_cases(fs::path(SHAFTS_SOURCE_DIR) / kStabilityCasesFile).size());
  std::set<std::string> names;
  for (const StabilityCase& c : cases) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    EXPECT_TRUE(c.modify) << c.name;
    for (const char* m : {"subtract", "subtract32", "fullvolume", "raymarch", "froxel", "epipolar"})
      EXPECT_TRUE(std::isfinite(c.bounds.of(m)) && c.bounds.of(m) > 0) << c.name << " / " << m;
  }
}

TEST_F(StabilityCasesFile, AGoodFileGivesItsCasesInOrder) {
  const std::vector<StabilityCase> cases = load_stability_cases(write(good_file().dump(2)));
  ASSERT_EQ(cases.size(), 2u);
  const StabilityCase& a = cases[0];
  EXPECT_EQ(a.name, "seven slices");
  EXPECT_EQ(a.scene, "valley.gltf");
  EXPECT_FALSE(a.slow);
  EXPECT_FALSE(a.empty_shielded_volume);
  EXPECT_TRUE(a.known_over_bound.empty());
  EXPECT_FALSE(a.check);
  EXPECT_EQ(a.bounds.of("subtract"), 0.01);
  EXPECT_EQ(a.bounds.of("subtract32"), 0.01);  // none stated: the subtract bound
  EXPECT_TRUE(std::isnan(a.bounds.subtract32));
  FrameSpec s;
  a.modify(s);
  EXPECT_EQ(s.shaft_slices, 7u);

  const StabilityCase& b = cases[1];
  EXPECT_EQ(b.name, "sun high");
  EXPECT_TRUE(b.slow);
  EXPECT_TRUE(b.empty_shielded_volume);
  EXPECT_EQ(b.bounds.of("subtract32"), 0.02);
  EXPECT_EQ(b.known_over_bound, std::vector<std::string>{"froxel"});
  EXPECT_EQ(b.known_reason, "the grid's leak");
  FrameSpec t;
  b.modify(t);
  EXPECT_NEAR(sun_angles(t.sun_direction).altitude, 45.0 * std::numbers::pi / 180.0, 1e-12);
}

TEST_F(StabilityCasesFile, NotJsonOrNoFileIsRefused) {
  EXPECT_NE(refusal_of_text("{\"cases\": [").find("is not JSON"), std::string::npos);
  const fs::path missing = dir_ / "none.json";
  try {
    load_stability_cases(missing);
    ADD_FAILURE() << "read a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), missing.string() + ": the file: cannot be read");
  }
}

// Each mistake, and the end of the message it gets (after "FILE: ").
TEST_F(StabilityCasesFile, EachMistakeIsRefusedNamingTheCaseAndTheField) {
  struct Mistake {
    std::function<void(json&)> make;
    std::string message;
  };
  const std::string second = "case 2 (\"sun high\"): ";
  const std::vector<Mistake> mistakes = {
      {[](json& j) { j["case"] = json::array(); },
       "the file: unknown key \"case\" (known: about, family_notes, cases)"},
      {[](json& j) { j.erase("cases"); }, "cases: missing field"},
      {[](json& j) { j["cases"] = json::array(); }, "cases: no cases"},
      {[](json& j) { j["cases"] = "none"; }, "cases: must be an array, is string \"none\""},
      {[](json& j) { j["family_notes"]["froxels"] = "x"; },
       "family_notes: unknown method family \"froxels\" (known: subtract, subtract32, "
       "fullvolume, raymarch, froxel, epipolar)"},
      {[](json& j) { j["cases"][1]["bound"] = 1; },
       second + "the case: unknown key \"bound\" (known: name, scene, setup, value, slow, "
                "empty_shielded_volume, bounds, shafts_effect, notes, known_over_bound)"},
      {[](json& j) { j["cases"][0].erase("name"); }, "case 1: name: missing field"},
      {[](json& j) { j["cases"][1].erase("scene"); }, second + "scene: missing field"},
      {[](json& j) { j["cases"][1]["scene"] = 3; },
       second + "scene: must be a string, is number 3"},
      {[](json& j) { j["cases"][1]["name"] = "seven slices"; },
       "case 2 (\"seven slices\"): name: \"seven slices\" is also case 1's"},
      {[](json& j) { j["cases"][1]["setup"] = "sun altitud"; },
       second + "setup: unknown setup \"sun altitud\" (known: "},
      {[](json& j) { j["cases"][1].erase("value"); },
       second + "value: missing field (the setup \"sun altitude\" takes one)"},
      {[](json& j) { j["cases"][1]["value"] = "45"; },
       second + "value: must be a number, is string \"45\""},
      {[](json& j) { j["cases"][0]["value"] = 2.5; },
       "case 1 (\"seven slices\"): value: must be a positive integer, is 2.5"},
      {[](json& j) { j["cases"][0]["value"] = 0; },
       "case 1 (\"seven slices\"): value: must be a positive integer, is 0"},
      {[](json& j) { j["cases"][1]["setup"] = "flat earth"; },
       second + "value: the setup \"flat earth\" takes no value"},
      {[](json& j) { j["cases"][1]["slow"] = "yes"; },
       second + "slow: must be true or false, is string \"yes\""},
      {[](json& j) { j["cases"][1].erase("bounds"); }, second + "bounds: missing field"},
      {[](json& j) { j["cases"][1]["bounds"].erase("froxel"); },
       second + "bounds.froxel: missing field"},
      {[](json& j) { j["cases"][1]["bounds"]["froxels"] = j["cases"][1]["bounds"]["froxel"]; },
       second + "bounds: unknown method family \"froxels\""},
      {[](json& j) { j["cases"][1]["bounds"]["raymarch"] = 0.001; },
       second + "bounds.raymarch: must be an object, is number 0.001"},
      {[](json& j) { j["cases"][1]["bounds"]["raymarch"].erase("reason"); },
       second + "bounds.raymarch.reason: missing field"},
      {[](json& j) { j["cases"][1]["bounds"]["raymarch"]["reason"] = ""; },
       second + "bounds.raymarch.reason: is empty: say where the bound comes from"},
      {[](json& j) { j["cases"][1]["bounds"]["raymarch"]["why"] = "x"; },
       second + "bounds.raymarch: unknown key \"why\" (known: bound, reason)"},
      {[](json& j) { j["cases"][1]["bounds"]["epipolar"]["bound"] = "0.1"; },
       second + "bounds.epipolar.bound: must be a number, is string \"0.1\""},
      {[](json& j) { j["cases"][1]["bounds"]["epipolar"]["bound"] = -0.1; },
       second + "bounds.epipolar.bound: must be a positive relative RMSE, is -0.1"},
      {[](json& j) { j["cases"][1]["bounds"]["subtract32"]["bound"] = 0; },
       second + "bounds.subtract32.bound: must be a positive relative RMSE, is 0"},
      {[](json& j) { j["cases"][1]["shafts_effect"] = -1; },
       second + "shafts_effect: must not be negative, is -1"},
      {[](json& j) { j["cases"][1]["known_over_bound"]["methods"] = {"froxels"}; },
       second + "known_over_bound.methods: unknown method family \"froxels\""},
      {[](json& j) { j["cases"][1]["known_over_bound"]["methods"] = json::array(); },
       second + "known_over_bound.methods: is empty"},
      {[](json& j) { j["cases"][1]["known_over_bound"].erase("reason"); },
       second + "known_over_bound.reason: missing field"},
  };
  for (const Mistake& m : mistakes) {
    json j = good_file();
    m.make(j);
    const std::string message = refusal(j);
    ASSERT_FALSE(message.empty()) << "read: " << m.message;
    const std::string after_file = message.substr(message.find(": ") + 2);
    EXPECT_EQ(after_file.rfind(m.message, 0), 0u) << after_file << "\nwanted: " << m.message;
  }
}

}  // namespace
}  // namespace shafts
