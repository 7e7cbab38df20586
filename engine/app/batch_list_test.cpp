// The batch's lazy work list against the eager one it replaces: the same items
// in the same order with the same names and settings, whole and sharded, on
// the sample sweep, the manifests tests/batch_test.cpp renders and random ones.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "engine/app/batch.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class BatchWorkList : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        fs::temp_directory_path() / ("shafts-batch-list-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) {
    fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

  // One image: a manifest of one scene and one value per key, as batch_list
  // names it (names and settings of single images are the eager code's too).
  BatchListItem single(const fs::path& scene, const json& combination,
                       std::optional<uint32_t> width, std::optional<uint32_t> height) {
    json m = {{"scenes", {fs::absolute(scene).string()}}, {"variants", combination}};
    const std::string path = write("single.json", m.dump());
    shafts::BatchList l = batch_list({path}, width, height);
    EXPECT_EQ(l.items.size(), 1u) << m.dump();
    BatchListItem it = l.items.at(0);
    it.scene = scene.string();
    return it;
  }

  // The work list as batch made it at once, kept as the lazy list's
  // reference: every argument in order; a manifest's scenes, each with every
  // block's cartesian product (keys in the key table's order, the last
  // fastest); repeats of one image dropped, and two different images with one
  // name an error (nullopt).
  std::optional<std::vector<BatchListItem>> eager(const std::vector<std::string>& inputs,
                                                  std::optional<uint32_t> width,
                                                  std::optional<uint32_t> height) {
    std::vector<BatchListItem> all;
    for (const std::string& a : inputs) {
      if (fs::path(a).extension() != ".json") {
        all.push_back(batch_list({a}, width, height).items.at(0));
        continue;
      }
      std::ifstream f(a);
      json m = json::parse(f);
      std::vector<json> blocks;
      if (!m.contains("variants"))
        blocks = {json::object()};
      else if (m["variants"].is_array())
        blocks = m["variants"].get<std::vector<json>>();
      else
        blocks = {m["variants"]};
      std::vector<json> combos;
      for (const json& block : blocks) {
        std::vector<json> product = {json::object()};
        for (const BatchKeyText& key : batch_key_texts()) {
          if (!block.contains(key.key)) continue;
          const json& v = block[key.key];
          std::vector<json> values =
              v.is_array() ? v.get<std::vector<json>>() : std::vector<json>{v};
          std::vector<json> next;
          for (const json& p : product)
            for (const json& x : values) {
              json q = p;
              q[key.key] = x;
              next.push_back(q);
            }
          product = next;
        }
        combos.insert(combos.end(), product.begin(), product.end());
      }
      for (const json& s : m["scenes"]) {
        fs::path scene = s.get<std::string>();
        if (scene.is_relative()) scene = fs::path(a).parent_path() / scene;
        for (const json& c : combos) all.push_back(single(scene, c, width, height));
      }
    }
    std::vector<BatchListItem> out;
    std::map<std::string, size_t> by_name;
    for (const BatchListItem& it : all) {
      auto [pos, fresh] = by_name.emplace(it.name, out.size());
      if (fresh) {
        out.push_back(it);
        continue;
      }
      const BatchListItem& first = out[pos->second];
      if (fs::weakly_canonical(first.scene) != fs::weakly_canonical(it.scene) ||
          json::parse(first.settings) != json::parse(it.settings))
        return std::nullopt;
    }
    return out;
  }

  // batch_list equals the eager list, whole and as shards; returns whether it
  // was lazy.
  bool expect_as_eager(const std::vector<std::string>& inputs, std::optional<uint32_t> width = {},
                       std::optional<uint32_t> height = {}) {
    std::optional<std::vector<BatchListItem>> want = eager(inputs, width, height);
    if (!want) {
      EXPECT_THROW(batch_list(inputs, width, height), std::runtime_error) << inputs[0];
      return false;
    }
    shafts::BatchList got = batch_list(inputs, width, height);
    EXPECT_EQ(got.size, want->size()) << inputs[0];
    EXPECT_EQ(got.items.size(), want->size()) << inputs[0];
    for (size_t k = 0; k < std::min(got.items.size(), want->size()); ++k) {
      EXPECT_EQ(got.items[k].name, (*want)[k].name) << inputs[0] << " item " << k;
      EXPECT_EQ(got.items[k].scene, (*want)[k].scene) << inputs[0] << " item " << k;
      EXPECT_EQ(json::parse(got.items[k].settings), json::parse((*want)[k].settings))
          << inputs[0] << " item " << k;
      EXPECT_EQ(got.items[k].settings, (*want)[k].settings) << inputs[0] << " item " << k;
    }
    for (uint64_t n : {2, 3, 7})
      for (uint64_t i = 0; i < n; i += 2) {
        std::vector<std::string> names;
        for (const BatchListItem& it : batch_list(inputs, width, height, i, n).items)
          names.push_back(it.name);
        std::vector<std::string> expected;
        for (size_t k = i; k < want->size(); k += n) expected.push_back((*want)[k].name);
        EXPECT_EQ(names, expected) << inputs[0] << " shard " << i << "/" << n;
      }
    return got.lazy;
  }

  fs::path dir_;
};

TEST_F(BatchWorkList, SampleSweepAndTheBatchTestsManifestsListAsBefore) {
  const fs::path sweep = fs::path(SHAFTS_SOURCE_DIR) / "scenes" / "sweep.json";
  EXPECT_TRUE(expect_as_eager({sweep.string()}));
  EXPECT_TRUE(expect_as_eager({sweep.string()}, 64));
  const std::string a = write("m/a.json", R"({"scenes": ["scenes/sky.gltf"],
    "variants": {"sun_altitude": [5, 9.5, -2], "size": ["32x18", "16x16"], "exposure": 4}})");
  const std::string b = write("m/b.json", R"({"scenes": ["scenes/sky.gltf"], "variants": [
    {"sun_azimuth": [0, 90], "width": 24, "height": 12},
    {"fov": 30, "projection": ["fisheye"]},
    {"sun_azimuth": 0, "width": 24, "height": 12}]})");
  const std::string c = write("m/c.json", R"({"scenes": ["scenes/sky.gltf"],
    "variants": {"slices": [16, 83], "method": "none"}})");
  const std::string sweep2 = write("sweep.json", R"({"scenes": ["sky.gltf"],
    "variants": {"sun_altitude": [5, 9, 20], "size": ["16x9", "8x8"]}})");
  const std::string methods = write("ms.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": ["subtract32", "fullvolume"], "slices": [8, 54, 16], "size": "32x18"}})");
  const std::string formats = write("f.json", R"({"scenes": ["valley.gltf"], "variants": {
    "image_format": ["shafts_shielded=R16G16B16A16_SFLOAT", "shafts_shielded=R32G32B32A32_SFLOAT"],
    "size": "32x18"}})");
  const std::string scales = write("s.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": ["subtract", "raymarch", "subtract_inplace"], "shaft_scale": [1, 0.5],
    "size": "32x18"}})");
  for (const std::string& m : {a, c, sweep2, methods, formats, scales})
    EXPECT_TRUE(expect_as_eager({m})) << m;
  // b.json lists one image twice: the list is made at once, as before.
  EXPECT_FALSE(expect_as_eager({b}));
  EXPECT_FALSE(expect_as_eager({b}, {}, 7));
  EXPECT_TRUE(expect_as_eager({a, c, (dir_ / "sky.gltf").string()}, 32, 18));
  EXPECT_FALSE(expect_as_eager({a, a}));
}

// Random manifests over keys whose name parts can be prefixes of one another
// ("_alt5", "_alt50"; "_subtract", "_subtract_inplace"), with repeated
// values, overlapping blocks, scenes given twice and scene stems that look
// like names ("sky_alt5").
TEST_F(BatchWorkList, RandomManifestsListAsTheEagerExpansionDoes) {
  std::mt19937 rng(20261225);
  auto pick = [&](size_t n) {
    return size_t(std::uniform_int_distribution<size_t>(0, n - 1)(rng));
  };
  const std::vector<std::pair<std::string, std::vector<json>>> pool = {
      {"sun_altitude", {5, 50, 9.5, -2, 0}},
      {"sun_azimuth", {0, 90, 9}},
      {"method", {"subtract", "subtract_inplace", "none", "fullvolume"}},
      {"slices", {8, 16, 83, 1}},
      {"exposure", {4, 1, 40}},
      {"projection", {"perspective", "fisheye"}},
      {"sun_disc", {"off", "on"}},
      {"image_format",
       {"shafts_shielded=R16G16B16A16_SFLOAT", "shafts_shielded=R32G32B32A32_SFLOAT"}},
      {"size", {"32x18", "16x16", "8x8"}},
      {"width", {24, 32}},
      {"height", {12, 18}}};
  const std::vector<std::string> scenes = {"sky.gltf",     "valley.gltf", "sky_alt5.gltf",
                                           "sub/sky.gltf", "./sky.gltf",  "sky_none.gltf"};
  size_t lazy = 0, cases = 120;
  for (size_t n = 0; n < cases; ++n) {
    auto block = [&] {
      json b = json::object();
      const size_t keys = 1 + pick(4);
      for (size_t k = 0; k < keys; ++k) {
        const auto& [key, values] = pool[pick(pool.size())];
        if ((key == "size" && (b.contains("width") || b.contains("height"))) ||
            ((key == "width" || key == "height") && b.contains("size")))
          continue;
        if (pick(4) == 0) {
          b[key] = values[pick(values.size())];
          continue;
        }
        // Mostly distinct values; now and then one repeated.
        std::vector<json> list;
        const size_t len = 1 + pick(std::min<size_t>(3, values.size()));
        for (size_t i = 0; list.size() < len && i < 8; ++i) {
          json v = values[pick(values.size())];
          if (pick(10) == 0 || std::find(list.begin(), list.end(), v) == list.end())
            list.push_back(v);
        }
        b[key] = list;
      }
      return b;
    };
    json m = {{"scenes", json::array()}};
    const size_t scene_count = 1 + (pick(3) == 0);
    for (size_t s = 0; s < scene_count; ++s) m["scenes"].push_back(scenes[pick(scenes.size())]);
    const size_t blocks = pick(4);
    if (blocks == 1) {
      m["variants"] = block();
    } else if (blocks > 1) {
      m["variants"] = json::array();
      for (size_t b = 0; b < blocks; ++b) m["variants"].push_back(block());
    }
    std::vector<std::string> inputs = {write("r" + std::to_string(n) + ".json", m.dump())};
    if (pick(4) == 0) inputs.push_back((dir_ / scenes[pick(scenes.size())]).string());
    std::optional<uint32_t> width, height;
    if (pick(3) == 0) width = 20;
    if (pick(3) == 0) height = 10;
    SCOPED_TRACE(m.dump());
    lazy += expect_as_eager(inputs, width, height);
  }
  // Most lists have no repeats: the lazy path is what these cases test.
  EXPECT_GT(lazy, cases / 2);
}

// 7 keys x 10 values: 10^7 images, of which a shard lists its own only.
TEST_F(BatchWorkList, AShardOfTenMillionListsOnlyItsOwnItems) {
  json variants = json::object();
  for (const char* key : {"sun_altitude", "sun_azimuth", "fov", "exposure", "camera_altitude",
                          "cloud_ambient", "terrain_ambient"}) {
    json values = json::array();
    for (int v = 1; v <= 10; ++v) values.push_back(v);
    variants[key] = values;
  }
  const std::string m =
      write("big.json", json({{"scenes", {"valley.gltf"}}, {"variants", variants}}).dump());
  shafts::BatchList l = batch_list({m}, {}, {}, 3, 1000);
  EXPECT_TRUE(l.lazy);
  EXPECT_EQ(l.size, 10000000u);
  ASSERT_EQ(l.items.size(), 10000u);
  // Item 3: the last key fastest; item 9,999,003 near the end.
  EXPECT_EQ(l.items.front().name, "valley_alt1_az1_amb1_tamb1_fov1_cam1_exp4");
  EXPECT_EQ(l.items.back().name, "valley_alt10_az10_amb10_tamb10_fov1_cam1_exp4");
}

TEST_F(BatchWorkList, AManifestOfMoreThanTwoToTheFortyImagesIsRefusedInOneLine) {
  json variants = json::object();
  for (const char* key : {"sun_altitude", "sun_azimuth", "fov", "exposure", "camera_altitude",
                          "cloud_ambient", "terrain_ambient"}) {
    json values = json::array();
    for (int v = 1; v <= 60; ++v) values.push_back(v);
    variants[key] = values;
  }
  const std::string m =
      write("huge.json", json({{"scenes", {"valley.gltf"}}, {"variants", variants}}).dump());
  try {
    batch_list({m}, {}, {});
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              m + ": 2799360000000 images, more than the 1099511627776 (2^40) one batch may list");
  }
}

}  // namespace
}  // namespace shafts
