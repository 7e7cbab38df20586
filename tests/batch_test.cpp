// `shafts batch` as a user meets it: the binary run as a process on tiny
// images (lavapipe on 2 cores), in a temporary directory.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "engine/app/sha256.h"
#include "engine/core/image_io.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

struct ProcessResult {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

// Runs `shafts batch ARGS` with validation on, in `dir`; captures stdout and stderr.
ProcessResult batch(const std::string& args, const TempDir& dir) {
  std::string cmd = "cd " + q(dir.path) + " && SHAFTS_VALIDATE=1 " + q(SHAFTS_BINARY) + " batch " +
                    args + " >stdout 2>stderr";
  int status = std::system(cmd.c_str());
  ProcessResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "stdout");
  r.err = slurp(dir / "stderr");
  return r;
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// The sample sky scene (no terrain: the cheapest frame), copied into `dir`.
void copy_sky(const fs::path& to) {
  fs::create_directories(to.parent_path());
  fs::copy_file(fs::path(SHAFTS_SOURCE_DIR) / "scenes" / "sky.gltf", to,
                fs::copy_options::overwrite_existing);
}

// --list: name, state, scene per line.
std::vector<std::string> listed(const std::string& out) {
  std::vector<std::string> names;
  std::istringstream s(out);
  for (std::string line; std::getline(s, line);) names.push_back(line.substr(0, line.find('\t')));
  return names;
}

fs::file_time_type mtime(const fs::path& p) { return fs::last_write_time(p); }

TEST(Batch, BadSceneIsReportedTheRestRenderThenSkipsUpToDateAndForceRedoes) {
  TempDir dir;
  copy_sky(dir / "sky.gltf");
  write(dir / "broken.gltf", "{ not json");
  const std::string args = "sky.gltf broken.gltf -o out --width 32 --height 18";

  ProcessResult r = batch(args, dir);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("1 rendered, 0 up to date, 1 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rendered sky_32x18"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("failed   broken_32x18"), std::string::npos) << r.out;
  // One line for the scene's problem, one for the summary of failures.
  EXPECT_EQ(r.err.rfind("shafts batch: broken.gltf: ", 0), 0u) << r.err;
  EXPECT_EQ(lines(r.err), 2u) << r.err;
  EXPECT_NE(r.err.find("shafts batch: 1 failed: broken_32x18"), std::string::npos) << r.err;
  for (const char* ext : {".exr", ".png", ".json"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / (std::string("sky_32x18") + ext))) << ext;
    EXPECT_FALSE(fs::exists(dir / "out" / (std::string("broken_32x18") + ext))) << ext;
  }
  ImageRGBA32F img = read_exr(dir / "out" / "sky_32x18.exr");
  EXPECT_EQ(img.width, 32u);
  EXPECT_EQ(img.height, 18u);
  EXPECT_EQ(read_png(dir / "out" / "sky_32x18.png").width, 32u);

  // The record: settings, effective frame, inputs with hashes, times, device, commit.
  nlohmann::json rec = nlohmann::json::parse(slurp(dir / "out" / "sky_32x18.json"));
  EXPECT_EQ(rec["settings"], nlohmann::json({{"width", 32}, {"height", 18}}));
  EXPECT_EQ(rec["frame"]["width"], 32);
  EXPECT_TRUE(rec["frame"]["sun"].contains("altitude_deg"));
  ASSERT_EQ(rec["inputs"].size(), 1u);
  EXPECT_EQ(rec["inputs"][0]["file"], "sky.gltf");
  // The file's SHA-256 in hex, by the function engine/app/sha256_test.cpp checks.
  EXPECT_EQ(rec["inputs"][0]["sha256"], sha256_file(dir / "sky.gltf").value());
  EXPECT_FALSE(rec["commit"].get<std::string>().empty());
  EXPECT_FALSE(rec["device"]["name"].get<std::string>().empty());
  EXPECT_FALSE(rec["device"]["driver"].get<std::string>().empty());
  // Pass times where the device has timestamps (SHAFTS_DEVICE_WITHOUT may mask them).
  if (environment_capability_mask() & capability_bit(Capability::Timestamps)) {
    EXPECT_TRUE(rec["pass_ms"].empty());
  } else {
    EXPECT_FALSE(rec["pass_ms"].empty());
    EXPECT_TRUE(rec["pass_ms"][0].contains("pass"));
  }
  EXPECT_GT(rec["wall_ms"].get<double>(), 0.0);
  EXPECT_EQ(rec["time"].get<std::string>().size(), 20u);  // 2025-01-31T12:00:00Z

  // Again: the good image is up to date (not rewritten), the bad scene fails again.
  const auto exr_time = mtime(dir / "out" / "sky_32x18.exr");
  const auto json_time = mtime(dir / "out" / "sky_32x18.json");
  r = batch(args, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("0 rendered, 1 up to date, 1 failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("up to date sky_32x18"), std::string::npos) << r.out;
  EXPECT_EQ(mtime(dir / "out" / "sky_32x18.exr"), exr_time);
  EXPECT_EQ(mtime(dir / "out" / "sky_32x18.json"), json_time);

  // --force renders it again.
  r = batch(args + " --force", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("1 rendered, 0 up to date, 1 failed"), std::string::npos) << r.out;
  EXPECT_NE(mtime(dir / "out" / "sky_32x18.json"), json_time);

  // Without the bad scene the batch succeeds, all up to date.
  r = batch("sky.gltf -o out --width 32 --height 18", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("0 rendered, 1 up to date, 0 failed"), std::string::npos) << r.out;

  // A changed input file makes it out of date; so does a missing image.
  write(dir / "sky.gltf", slurp(dir / "sky.gltf") + "\n");
  r = batch("sky.gltf -o out --width 32 --height 18", dir);
  EXPECT_NE(r.out.find("1 rendered, 0 up to date, 0 failed"), std::string::npos) << r.out;
  fs::remove(dir / "out" / "sky_32x18.png");
  r = batch("sky.gltf -o out --width 32 --height 18", dir);
  EXPECT_NE(r.out.find("1 rendered, 0 up to date, 0 failed"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "sky_32x18.png"));
}

// Uris are decoded as the loader decodes them: a buffer's "ter+rain.bin" is
// the file "ter rain.bin" (a '+' is a space, as tinygltf reads it), a volume's
// "cumu%20lus.raw" is that very name. Each scene file also has a decoy: the
// name another reading of its uri gives. The image is out of date when a file
// the loader reads changes, and not when a decoy does.
TEST(Batch, InputsAreTheFilesTheLoaderReadsUrisDecodedAsItDecodesThem) {
  TempDir dir;
  const fs::path scenes = fs::path(SHAFTS_SOURCE_DIR) / "scenes";
  std::string gltf = slurp(scenes / "cumulus.gltf");
  for (auto [from, to] : {std::pair{"\"terrain.bin\"", "\"ter+rain.bin\""},
                          std::pair{"\"cumulus.raw\"", "\"cumu%20lus.raw\""}}) {
    ASSERT_NE(gltf.find(from), std::string::npos) << from;
    gltf.replace(gltf.find(from), std::string(from).size(), to);
  }
  write(dir / "c.gltf", gltf);
  const std::pair<const char*, const char*> files[] = {{"ter rain.bin", "terrain.bin"},
                                                       {"ter+rain.bin", "terrain.bin"},
                                                       {"cumu%20lus.raw", "cumulus.raw"},
                                                       {"cumu lus.raw", "cumulus.raw"}};
  for (auto [name, from] : files) fs::copy_file(scenes / from, dir / name);
  const std::string args = "c.gltf -o out --width 32 --height 18";
  ProcessResult r = batch(args, dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("1 rendered, 0 up to date, 0 failed"), std::string::npos) << r.out;
  nlohmann::json rec = nlohmann::json::parse(slurp(dir / "out" / "c_32x18.json"));
  std::set<std::string> inputs;
  for (const nlohmann::json& i : rec["inputs"]) inputs.insert(i["file"].get<std::string>());
  EXPECT_EQ(inputs, (std::set<std::string>{"c.gltf", "ter rain.bin", "cumu%20lus.raw"}))
      << rec["inputs"].dump();

  // One byte changed (the low byte of the first vertex's height, a voxel),
  // then put back; --list says whether the image would render again.
  auto state_after_changing = [&](const char* name) {
    const fs::path p = dir / name;
    const std::string before = slurp(p);
    std::string changed = before;
    changed[4] = char(changed[4] ^ 1);
    std::ofstream(p, std::ios::binary) << changed;
    ProcessResult l = batch(args + " --list", dir);
    std::ofstream(p, std::ios::binary) << before;
    EXPECT_EQ(l.code, 0) << l.err;
    return l.out.substr(0, l.out.find('\n'));
  };
  EXPECT_EQ(state_after_changing("ter rain.bin"), "c_32x18\tto render\tc.gltf");
  EXPECT_EQ(state_after_changing("cumu%20lus.raw"), "c_32x18\tto render\tc.gltf");
  EXPECT_EQ(state_after_changing("ter+rain.bin"), "c_32x18\tup to date\tc.gltf");
  EXPECT_EQ(state_after_changing("cumu lus.raw"), "c_32x18\tup to date\tc.gltf");
}

TEST(Batch, ManifestExpandsToTheProductOfItsVariants) {
  TempDir dir;
  copy_sky(dir / "m" / "scenes" / "sky.gltf");
  // Scene paths are relative to the manifest; a scalar is a list of one.
  write(dir / "m" / "a.json", R"({"scenes": ["scenes/sky.gltf"],
    "variants": {"sun_altitude": [5, 9.5, -2], "size": ["32x18", "16x16"], "exposure": 4}})");
  ProcessResult r = batch("m/a.json --list", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(listed(r.out),
            (std::vector<std::string>{"sky_alt5_exp4_32x18", "sky_alt5_exp4_16x16",
                                      "sky_alt9.5_exp4_32x18", "sky_alt9.5_exp4_16x16",
                                      "sky_alt-2_exp4_32x18", "sky_alt-2_exp4_16x16"}));
  EXPECT_NE(r.out.find("\tto render\t"), std::string::npos) << r.out;

  // A list of variant objects is the union of their products; repeats render once.
  write(dir / "m" / "b.json", R"({"scenes": ["scenes/sky.gltf"], "variants": [
    {"sun_azimuth": [0, 90], "width": 24, "height": 12},
    {"fov": 30, "projection": ["fisheye"]},
    {"sun_azimuth": 0, "width": 24, "height": 12}]})");
  r = batch("m/b.json --list", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(listed(r.out),
            (std::vector<std::string>{"sky_az0_24x12", "sky_az90_24x12", "sky_fov30_fisheye"}));
  // Shaft method and slices name their images by the method and n<slices>.
  write(dir / "m" / "c.json",
        R"({"scenes": ["scenes/sky.gltf"], "variants": {"slices": [16, 83], "method": "none"}})");
  r = batch("m/c.json --list", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(listed(r.out), (std::vector<std::string>{"sky_none_n16", "sky_none_n83"}));
  // --width/--height fill in what the manifest leaves unset.
  r = batch("m/b.json --list --height 7", dir);
  EXPECT_EQ(listed(r.out),
            (std::vector<std::string>{"sky_az0_24x12", "sky_az90_24x12", "sky_fov30_fisheye_h7"}));
}

TEST(Batch, ShardsCoverTheWorkExactlyOnce) {
  TempDir dir;
  copy_sky(dir / "sky.gltf");
  write(
      dir / "sweep.json",
      R"({"scenes": ["sky.gltf"], "variants": {"sun_altitude": [5, 9, 20], "size": ["16x9", "8x8"]}})");
  ProcessResult all = batch("sweep.json --list", dir);
  ASSERT_EQ(all.code, 0) << all.err;
  std::vector<std::string> every = listed(all.out);
  ASSERT_EQ(every.size(), 6u);
  std::vector<std::string> s0 = listed(batch("sweep.json --list --shard 0/2", dir).out);
  std::vector<std::string> s1 = listed(batch("sweep.json --list --shard 1/2", dir).out);
  // Item k goes to shard k mod N.
  EXPECT_EQ(s0, (std::vector<std::string>{every[0], every[2], every[4]}));
  EXPECT_EQ(s1, (std::vector<std::string>{every[1], every[3], every[5]}));

  // Rendered as two shards (one with two jobs) into one directory: every image
  // once, and then the whole batch is up to date.
  ProcessResult r0 = batch("sweep.json -o out --shard 0/2 --jobs 2", dir);
  ASSERT_EQ(r0.code, 0) << r0.err;
  EXPECT_NE(r0.out.find("3 images (shard 0/2 of 6): 3 to render, 0 up to date, 2 jobs"),
            std::string::npos)
      << r0.out;
  EXPECT_NE(r0.out.find("3 rendered, 0 up to date, 0 failed"), std::string::npos) << r0.out;
  ProcessResult r1 = batch("sweep.json -o out --shard 1/2", dir);
  ASSERT_EQ(r1.code, 0) << r1.err;
  EXPECT_NE(r1.out.find("3 rendered, 0 up to date, 0 failed"), std::string::npos) << r1.out;
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "out")) files.insert(e.path().filename());
  std::set<std::string> expected;
  for (const std::string& n : every)
    for (const char* ext : {".exr", ".png", ".json"}) expected.insert(n + ext);
  EXPECT_EQ(files, expected);
  ProcessResult again = batch("sweep.json -o out", dir);
  EXPECT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("0 rendered, 6 up to date, 0 failed"), std::string::npos) << again.out;
}

TEST(Batch, BadManifestsNameTheFileAndKeyAndRenderNothing) {
  TempDir dir;
  copy_sky(dir / "sky.gltf");
  struct Case {
    std::string manifest, expect;
  } cases[] = {
      {R"({"scenes": ["sky.gltf"], "variants": {"sun_altitud": [5]}})",
       "m.json: variants.sun_altitud: unknown key (expected one of "},
      {R"({"scene": ["sky.gltf"]})", "m.json: scene: unknown key (expected scenes, variants)"},
      {R"({"scenes": ["sky.gltf"], "variants": {"sun_altitude": [5, 95]}})",
       "m.json: variants.sun_altitude[1]: expected a number in [-90, 90], got 95"},
      {R"({"scenes": ["sky.gltf"], "variants": [{"width": [32]}, {"size": "32"}]})",
       "m.json: variants[1].size: expected \"WxH\""},
      {R"({"scenes": ["sky.gltf"], "variants": {"width": []}})",
       "m.json: variants.width: is empty"},
      {R"({"scenes": [3]})", "m.json: scenes[0]: expected a file name, got 3"},
      {"[1, 2", "m.json: json: not valid JSON"},
      {R"({"scenes": ["sky.gltf"], "variants": {"method": ["subtract", "shielded"]}})",
       "m.json: variants.method[1]: expected one of "
       "subtract|subtract32|subtract_inplace|fullvolume|raymarch|froxel|epipolar|none, "
       "got \"shielded\"\n"},
      {R"({"scenes": ["sky.gltf"], "variants": {"method": 3}})",
       "m.json: variants.method: expected one of subtract|"},
      {R"({"scenes": ["sky.gltf"], "variants": {"slices": [8, 0]}})",
       "m.json: variants.slices[1]: expected an integer in [1, 4096], got 0\n"},
      {R"({"scenes": ["sky.gltf"], "variants": {"slices": 4097}})",
       "m.json: variants.slices: expected an integer in [1, 4096], got 4097\n"},
      {R"({"scenes": ["sky.gltf"], "variants": {"slices": 8.5}})",
       "m.json: variants.slices: expected an integer in [1, 4096], got 8.5\n"},
      // image_format's comma list: an empty item is named as such, in a
      // value or in one of a list's.
      {R"({"scenes": ["sky.gltf"], "variants": {"image_format": "a=R16_SFLOAT,,b=R16_SFLOAT"}})",
       "m.json: variants.image_format: an empty item in 'a=R16_SFLOAT,,b=R16_SFLOAT'\n"},
      {R"({"scenes": ["sky.gltf"], "variants": {"image_format": ["a=R16_SFLOAT", "a=R32_SFLOAT,"]}})",
       "m.json: variants.image_format[1]: an empty item in 'a=R32_SFLOAT,'\n"},
      {R"({"scenes": ["sky.gltf"], "variants": {"image_format": ""}})",
       "m.json: variants.image_format: expected \"NAME=FORMAT[,NAME=FORMAT...]\", got \"\"\n"},
      {R"({"scenes": ["sky.gltf"], "variants": {"image_format": "a=R16_SFLOAT,b"}})",
       "m.json: variants.image_format: expected NAME=FORMAT (e.g. "},
  };
  for (const Case& c : cases) {
    write(dir / "m.json", c.manifest);
    ProcessResult r = batch("m.json sky.gltf -o out", dir);
    EXPECT_EQ(r.code, 1) << c.manifest;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("shafts batch: " + c.expect, 0), 0u) << r.err;
    EXPECT_EQ(r.out, "") << c.manifest;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.manifest;
  }
  ProcessResult r = batch("missing.json -o out", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "shafts batch: missing.json: file: cannot be read\n");
  // Two different scenes that would write one image name.
  copy_sky(dir / "a" / "sky.gltf");
  copy_sky(dir / "b" / "sky.gltf");
  r = batch("a/sky.gltf b/sky.gltf -o out", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("output name 'sky' would be written for both a/sky.gltf and b/sky.gltf"),
            std::string::npos)
      << r.err;
}

// A sweep over shaft method x slices on the valley (terrain: the shafts pass
// runs): every image distinct, named by both, with both in the record's
// settings and frame, and up to date on a second run.
TEST(Batch, MethodTimesSlicesSweepRendersDistinctNamedImages) {
  TempDir dir;
  for (const char* f : {"valley.gltf", "terrain.bin"})
    fs::copy_file(fs::path(SHAFTS_SOURCE_DIR) / "scenes" / f, dir / f);
  write(dir / "m.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": ["subtract32", "fullvolume"], "slices": [8, 54], "size": "32x18"}})");
  ProcessResult r = batch("m.json -o out", dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NE(r.out.find("4 rendered, 0 up to date, 0 failed"), std::string::npos) << r.out;
  struct Image {
    std::string name, method;
    int slices;
  } images[] = {{"valley_subtract32_n8_32x18", "subtract32", 8},
                {"valley_subtract32_n54_32x18", "subtract32", 54},
                {"valley_fullvolume_n8_32x18", "fullvolume", 8},
                {"valley_fullvolume_n54_32x18", "fullvolume", 54}};
  std::vector<std::vector<float>> pixels;
  for (const Image& im : images) {
    nlohmann::json rec = nlohmann::json::parse(slurp(dir / "out" / (im.name + ".json")));
    EXPECT_EQ(rec["settings"],
              nlohmann::json(
                  {{"method", im.method}, {"slices", im.slices}, {"width", 32}, {"height", 18}}))
        << im.name;
    EXPECT_EQ(rec["frame"]["shaft_method"], im.method) << im.name;
    EXPECT_EQ(rec["frame"]["shaft_slices"], im.slices) << im.name;
    EXPECT_EQ(rec["frame"]["shafts"], true) << im.name;
    pixels.push_back(read_exr(dir / "out" / (im.name + ".exr")).rgba);
    ASSERT_EQ(pixels.back().size(), 32u * 18u * 4u) << im.name;
  }
  for (size_t i = 0; i < pixels.size(); ++i)
    for (size_t j = i + 1; j < pixels.size(); ++j)
      EXPECT_NE(pixels[i], pixels[j]) << images[i].name << " and " << images[j].name;

  // The same manifest again: all up to date; another slice count renders only its own.
  r = batch("m.json -o out", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("0 rendered, 4 up to date, 0 failed"), std::string::npos) << r.out;
  write(dir / "m.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": ["subtract32", "fullvolume"], "slices": [8, 54, 16], "size": "32x18"}})");
  r = batch("m.json -o out --list", dir);
  EXPECT_NE(r.out.find("valley_fullvolume_n16_32x18\tto render"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("valley_fullvolume_n54_32x18\tup to date"), std::string::npos) << r.out;
}

// shaft_density, slice_offsets, epipolar_trees, cloud_ambient and terrain_ambient: named parts,
// recorded in the settings and the frame, and the very image `render` makes with the same options.
TEST(Batch, ShaftDensityAndAmbientsAreKeysLikeRendersOptions) {
  TempDir dir;
  for (const char* f : {"valley.gltf", "cumulus.gltf", "terrain.bin", "cumulus.raw"})
    fs::copy_file(fs::path(SHAFTS_SOURCE_DIR) / "scenes" / f, dir / f);
  write(dir / "d.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": "subtract32", "shaft_density": ["constant", "local"], "size": "32x18"}})");
  write(dir / "a.json", R"({"scenes": ["cumulus.gltf"], "variants": {
    "method": "none", "cloud_ambient": [0, 0.5], "size": "32x18"}})");
  write(dir / "t.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": "none", "terrain_ambient": [0, 0.4], "size": "32x18"}})");
  write(dir / "o.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": "subtract32", "slice_offsets": ["midpoint", "interleaved"], "size": "32x18"}})");
  write(dir / "e.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": "epipolar", "epipolar_trees": ["off", "on"], "size": "32x18"}})");
  for (const char* m : {"d.json", "a.json", "t.json", "o.json", "e.json"}) {
    ProcessResult r = batch(std::string(m) + " -o out", dir);
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("2 rendered, 0 up to date, 0 failed"), std::string::npos) << r.out;
  }
  auto record = [&](const std::string& name) {
    return nlohmann::json::parse(slurp(dir / "out" / (name + ".json")));
  };
  auto pixels = [&](const std::string& name) {
    return read_exr(dir / "out" / (name + ".exr")).rgba;
  };
  EXPECT_EQ(record("valley_subtract32_local_32x18")["settings"]["shaft_density"], "local");
  EXPECT_EQ(record("valley_subtract32_local_32x18")["frame"]["shaft_density"], "local");
  EXPECT_EQ(record("valley_subtract32_constant_32x18")["frame"]["shaft_density"], "constant");
  EXPECT_EQ(record("cumulus_none_amb0.5_32x18")["frame"]["cloud_ambient"], 0.5);
  EXPECT_EQ(record("cumulus_none_amb0_32x18")["frame"]["cloud_ambient"], 0.0);
  EXPECT_NE(pixels("valley_subtract32_local_32x18"), pixels("valley_subtract32_constant_32x18"));
  EXPECT_NE(pixels("cumulus_none_amb0.5_32x18"), pixels("cumulus_none_amb0_32x18"));
  EXPECT_EQ(record("valley_none_tamb0.4_32x18")["frame"]["terrain_ambient"], 0.4);
  EXPECT_NE(pixels("valley_none_tamb0.4_32x18"), pixels("valley_none_tamb0_32x18"));
  EXPECT_EQ(record("valley_subtract32_midpoint_32x18")["frame"]["slice_offsets"], "midpoint");
  EXPECT_NE(pixels("valley_subtract32_midpoint_32x18"),
            pixels("valley_subtract32_interleaved_32x18"));
  EXPECT_EQ(record("valley_epipolar_treeson_32x18")["frame"]["epipolar_trees"], true);
  EXPECT_EQ(record("valley_epipolar_treesoff_32x18")["frame"]["epipolar_trees"], false);
  // The trees decide the same steps the plain march tests (passes/epipolar.cpp).
  EXPECT_EQ(pixels("valley_epipolar_treeson_32x18"), pixels("valley_epipolar_treesoff_32x18"));
  for (auto [scene, options, name] :
       {std::tuple{"valley.gltf", "--method subtract32 --shaft-density local",
                   "valley_subtract32_local_32x18"},
        std::tuple{"cumulus.gltf", "--method none --cloud-ambient 0.5",
                   "cumulus_none_amb0.5_32x18"},
        std::tuple{"valley.gltf", "--method none --terrain-ambient 0.4",
                   "valley_none_tamb0.4_32x18"},
        std::tuple{"valley.gltf", "--method subtract32 --slice-offsets midpoint",
                   "valley_subtract32_midpoint_32x18"},
        std::tuple{"valley.gltf", "--method epipolar --epipolar-trees on",
                   "valley_epipolar_treeson_32x18"}}) {
    std::string cmd = "cd " + q(dir.path) + " && " + q(SHAFTS_BINARY) + " render " + scene + " " +
                      options + " --width 32 --height 18 -o r.exr >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    EXPECT_EQ(read_exr(dir / "r.exr").rgba, pixels(name)) << name;
  }
}

// shaft_scale: a named part, recorded in the frame, the very image `render
// --shaft-scale` makes; a method that takes no reduced scale fails that item
// with the reason, and the others still render.
TEST(Batch, ShaftScaleIsAKeyLikeRendersOption) {
  TempDir dir;
  for (const char* f : {"valley.gltf", "terrain.bin"})
    fs::copy_file(fs::path(SHAFTS_SOURCE_DIR) / "scenes" / f, dir / f);
  write(dir / "s.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": ["subtract", "raymarch"], "shaft_scale": [1, 0.5], "size": "32x18"}})");
  ProcessResult r = batch("s.json -o out", dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("3 rendered, 0 up to date, 1 failed"), std::string::npos) << r.out;
  EXPECT_NE((r.out + r.err).find("subtract and subtract32 methods only, not raymarch"),
            std::string::npos)
      << r.out << r.err;
  auto record = [&](const std::string& name) {
    return nlohmann::json::parse(slurp(dir / "out" / (name + ".json")));
  };
  EXPECT_EQ(record("valley_subtract_ss0.5_32x18")["frame"]["shaft_scale"], 0.5);
  EXPECT_EQ(record("valley_subtract_ss1_32x18")["frame"]["shaft_scale"], 1.0);
  std::string cmd = "cd " + q(dir.path) + " && " + q(SHAFTS_BINARY) +
                    " render valley.gltf --method subtract --shaft-scale 0.5 --width 32 "
                    "--height 18 -o r.exr >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::vector<float> half = read_exr(dir / "r.exr").rgba;
  EXPECT_EQ(half, read_exr(dir / "out" / "valley_subtract_ss0.5_32x18.exr").rgba);
  EXPECT_NE(half, read_exr(dir / "out" / "valley_subtract_ss1_32x18.exr").rgba);
}

// image_format is a key like `render --image-format`: each value renders the
// image render makes with that override; a bad one stops the batch.
TEST(Batch, ImageFormatIsAKeyLikeRendersOption) {
  TempDir dir;
  for (const char* f : {"valley.gltf", "terrain.bin"})
    fs::copy_file(fs::path(SHAFTS_SOURCE_DIR) / "scenes" / f, dir / f);
  write(dir / "f.json", R"({"scenes": ["valley.gltf"], "variants": {
    "image_format": ["shafts_shielded=R16G16B16A16_SFLOAT", "shafts_shielded=R32G32B32A32_SFLOAT"],
    "size": "32x18"}})");
  ProcessResult r = batch("f.json -o out", dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const std::string f32 = "valley_fmtshafts_shielded-R32G32B32A32_SFLOAT_32x18";
  nlohmann::json rec = nlohmann::json::parse(slurp(dir / "out" / (f32 + ".json")));
  EXPECT_EQ(rec["frame"]["image_formats"][0][1], "R32G32B32A32_SFLOAT");
  std::string cmd = "cd " + q(dir.path) + " && " + q(SHAFTS_BINARY) +
                    " render valley.gltf --image-format shafts_shielded=R32G32B32A32_SFLOAT "
                    "--width 32 --height 18 -o r.exr >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_EQ(read_exr(dir / "r.exr").rgba, read_exr(dir / "out" / (f32 + ".exr")).rgba);
  write(dir / "bad.json", R"({"scenes": ["valley.gltf"], "variants": {"image_format": "x=RGBA"}})");
  ProcessResult bad = batch("bad.json -o out2", dir);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("'RGBA' is not a Vulkan format name"), std::string::npos) << bad.err;
}

// shadow_map_size varies the shadow map between the items one renderer draws
// in turn: each image is the very image `render --shadow-map-size` makes.
TEST(Batch, ShadowMapSizeIsAKeyAndEachSizeRendersAsRenderDoes) {
  TempDir dir;
  for (const char* f : {"valley.gltf", "terrain.bin"})
    fs::copy_file(fs::path(SHAFTS_SOURCE_DIR) / "scenes" / f, dir / f);
  write(dir / "s.json", R"({"scenes": ["valley.gltf"], "variants": {
    "method": "subtract", "shadow_map_size": [256, 64], "size": "32x18"}})");
  ProcessResult r = batch("s.json -o out", dir);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("2 rendered, 0 up to date, 0 failed"), std::string::npos) << r.out;
  auto pixels = [&](const std::string& name) {
    return read_exr(dir / "out" / (name + ".exr")).rgba;
  };
  EXPECT_NE(pixels("valley_subtract_sm64_32x18"), pixels("valley_subtract_sm256_32x18"));
  for (const char* n : {"64", "256"}) {
    std::string cmd = "cd " + q(dir.path) + " && " + q(SHAFTS_BINARY) +
                      " render valley.gltf --method subtract --shadow-map-size " + n +
                      " --width 32 --height 18 -o r.exr >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    EXPECT_EQ(read_exr(dir / "r.exr").rgba,
              pixels(std::string("valley_subtract_sm") + n + "_32x18"))
        << n;
  }
}

// A CSV line's cells (quoted cells as CSV quotes them).
std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> cells(1);
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      cells.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.emplace_back();
    } else {
      cells.back() += c;
    }
  }
  return cells;
}

TEST(Batch, SummaryTablesEachImageAndFailureAndIsRebuiltFromTheRecordsAlone) {
  TempDir dir;
  copy_sky(dir / "sky.gltf");
  write(dir / "broken.gltf", "{ not json");
  write(
      dir / "m.json",
      R"({"scenes": ["sky.gltf", "broken.gltf"], "variants": {"sun_altitude": [20, 5], "size": "16x9"}})");
  ProcessResult r = batch("m.json -o out --summary", dir);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("shafts batch: summary of 4 images (2 rendered, 2 failed): out/summary.csv, "
                       "out/summary.json"),
            std::string::npos)
      << r.out;
  // A failed item leaves its failure record, not an image record.
  EXPECT_TRUE(fs::exists(dir / "out" / "broken_alt5_16x9.failed.json"));
  EXPECT_FALSE(fs::exists(dir / "out" / "broken_alt5_16x9.json"));

  const std::string csv = slurp(dir / "out" / "summary.csv");
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) rows.push_back(csv_cells(line));
  ASSERT_EQ(rows.size(), 5u) << csv;  // the header, one row per image
  const std::vector<std::string>& head = rows[0];
  // The one setting that varies is a column; width and height do not vary.
  EXPECT_EQ(std::vector<std::string>(head.begin(), head.begin() + 4),
            (std::vector<std::string>{"name", "status", "scene", "sun_altitude"}));
  for (const char* column : {"wall_ms", "gpu_ms", "frame.width", "device", "commit", "error"})
    EXPECT_NE(std::find(head.begin(), head.end(), column), head.end()) << column;
  EXPECT_EQ(std::find(head.begin(), head.end(), "width"), head.end());
  // A column per pass where the device has timestamps (SHAFTS_DEVICE_WITHOUT may mask them).
  const bool pass_columns = std::find_if(head.begin(), head.end(), [](const std::string& c) {
                              return c.rfind("gpu_ms.", 0) == 0;
                            }) != head.end();
  EXPECT_EQ(pass_columns,
            !(environment_capability_mask() & capability_bit(Capability::Timestamps)));
  // By scene, then by altitude as a number.
  std::vector<std::string> names, errors;
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), head.size()) << csv;
    names.push_back(rows[i][0]);
    errors.push_back(rows[i].back());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"broken_alt5_16x9", "broken_alt20_16x9",
                                             "sky_alt5_16x9", "sky_alt20_16x9"}));
  EXPECT_EQ(rows[1][1], "failed");
  EXPECT_EQ(errors[0].rfind("broken.gltf: ", 0), 0u) << errors[0];
  EXPECT_EQ(errors[0].find('\n'), std::string::npos);
  EXPECT_EQ(errors[2], "");
  EXPECT_EQ(rows[3][1], "rendered");
  nlohmann::json js = nlohmann::json::parse(slurp(dir / "out" / "summary.json"));
  EXPECT_EQ(js["keys"], nlohmann::json({"sun_altitude"}));
  EXPECT_EQ(js["images"].size(), 4u);
  EXPECT_EQ(js["images"][0]["error"], errors[0]);
  EXPECT_EQ(js["images"][2]["files"]["png"], "sky_alt5_16x9.png");

  // The contact sheet, where python3 with matplotlib is there to draw it.
  const bool matplotlib =
      std::system(
          "{ python3 -c 'import matplotlib' || /usr/bin/python3 -c 'import matplotlib'; } "
          ">/dev/null 2>&1") == 0;
  if (matplotlib) {
    EXPECT_GT(read_png(dir / "out" / "contact_sheet.png").width, 0u);
  }

  // Rebuilt from the records alone: the same bytes.
  const std::string json_text = slurp(dir / "out" / "summary.json");
  for (const char* f : {"summary.csv", "summary.json", "contact_sheet.png"})
    fs::remove(dir / "out" / f);
  r = batch("-o out --summary", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "out" / "summary.csv"), csv);
  EXPECT_EQ(slurp(dir / "out" / "summary.json"), json_text);
  EXPECT_EQ(fs::exists(dir / "out" / "contact_sheet.png"), matplotlib);

  // Mended, the scene renders and its failures leave the table.
  copy_sky(dir / "broken.gltf");
  r = batch("m.json -o out --summary", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("summary of 4 images (4 rendered, 0 failed)"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "out" / "broken_alt5_16x9.failed.json"));
  EXPECT_EQ(slurp(dir / "out" / "summary.csv").find(",failed,"), std::string::npos);

  // No such folder: one line, exit 1.
  r = batch("-o nowhere --summary", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
}

TEST(Batch, BadCommandLinesAreUsageErrors) {
  TempDir dir;
  copy_sky(dir / "sky.gltf");
  for (const std::string& bad :
       {std::string("sky.gltf -o out --shard 2/2"), std::string("sky.gltf -o out --shard 0/0"),
        std::string("sky.gltf -o out --shard 1"), std::string("sky.gltf -o out --shard a/b"),
        std::string("sky.gltf -o out --jobs 0"), std::string("sky.gltf"), std::string("-o out"),
        std::string("sky.gltf -o out --bogus"), std::string("--summary"),
        std::string("-o out --summary --list")}) {
    ProcessResult r = batch(bad, dir);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_EQ(lines(r.err), 1u) << bad << ": " << r.err;
    EXPECT_EQ(r.err.rfind("shafts batch: ", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << bad;
  }
  EXPECT_EQ(batch("sky.gltf -o out --shard 2/2", dir).err,
            "shafts batch: --shard: expected I/N with 0 <= I < N, got '2/2'\n");
  ProcessResult help = batch("--help", dir);
  EXPECT_EQ(help.code, 0);
  for (const char* opt : {"--output", "--jobs", "--force", "--shard", "--list", "--width",
                          "--height", "--summary", "--device", "--validate", "--version"})
    EXPECT_NE(help.out.find(opt), std::string::npos) << opt;
  ProcessResult version = batch("--version", dir);
  EXPECT_EQ(version.code, 0);
  EXPECT_EQ(version.out.rfind("shafts ", 0), 0u) << version.out;
}

TEST(Batch, NoDeviceStopsTheBatchAndCountsEveryImageFailed) {
  TempDir dir;
  copy_sky(dir / "sky.gltf");
  write(dir / "m.json", R"({"scenes": ["sky.gltf"], "variants": {"sun_altitude": [5, 9, 20]}})");
  ProcessResult r = batch("m.json -o out --width 8 --height 8 --device no-such-device", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("0 rendered, 0 up to date, 3 failed"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.rfind("shafts batch: device: ", 0), 0u) << r.err;
  EXPECT_EQ(lines(r.err), 2u) << r.err;  // the device's problem, the failures
  EXPECT_NE(r.err.find("2 not attempted"), std::string::npos) << r.err;
}

// On a terminal (script(1) makes one): a \r progress bar, colour unless NO_COLOR.
TEST(Batch, ProgressBarOnATerminalRespectsNoColor) {
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "no script(1)";
  TempDir dir;
  copy_sky(dir / "sky.gltf");
  write(dir / "broken.gltf", "{ not json");
  auto on_tty = [&](const std::string& env) {
    std::string inner = env + " SHAFTS_VALIDATE=1 " + q(SHAFTS_BINARY) +
                        " batch sky.gltf broken.gltf -o out --force --width 8 --height 8";
    std::string cmd =
        "cd " + q(dir.path) + " && TERM=xterm script -qec \"" + inner + "\" /dev/null >tty 2>&1";
    int status = std::system(cmd.c_str());
    (void)status;
    return slurp(dir / "tty");
  };
  std::string colored = on_tty("");
  EXPECT_NE(colored.find("\r["), std::string::npos) << colored;
  EXPECT_NE(colored.find("2/2"), std::string::npos) << colored;
  EXPECT_NE(colored.find("\033[31m"), std::string::npos) << colored;
  EXPECT_NE(colored.find("1 rendered, 0 up to date, "), std::string::npos) << colored;
  EXPECT_EQ(colored.find("[1/2] rendered"), std::string::npos) << "no per-image lines";
  std::string plain = on_tty("NO_COLOR=1");
  EXPECT_NE(plain.find("\r["), std::string::npos) << plain;
  EXPECT_EQ(plain.find("\033["), std::string::npos) << plain;
}

}  // namespace
}  // namespace shafts
