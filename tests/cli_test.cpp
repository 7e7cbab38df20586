// The command line as a user meets it: the shafts binary run as a process.
#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "engine/app/settings.h"
#include "engine/core/image_io.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

using test::TempDir;

struct ProcessResult {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs `shafts ARGS` with validation on (in the folder `cwd` when given,
// with the binary `binary` when given); captures stdout and stderr.
ProcessResult shafts(const std::string& args, const TempDir& dir,
                     const std::filesystem::path& cwd = {},
                     const std::filesystem::path& binary = SHAFTS_BINARY) {
  std::string cmd = (cwd.empty() ? "" : "cd '" + cwd.string() + "' && ") + "SHAFTS_VALIDATE=1 '" +
                    binary.string() + "' " + args + " >'" + (dir / "stdout").string() + "' 2>'" +
                    (dir / "stderr").string() + "'";
  int status = std::system(cmd.c_str());
  ProcessResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "stdout");
  r.err = slurp(dir / "stderr");
  return r;
}

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

TEST(Cli, RenderWritesExrAndPngOfTheRequestedSize) {
  TempDir dir;
  auto exr = dir / "sky.exr", png = dir / "sky.png";
  ProcessResult r =
      shafts("render '" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/sky.gltf' -o '" + exr.string() +
                 "' --png '" + png.string() + "' --width 40 --height 30 --sun-altitude 9",
             dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  ImageRGBA32F img = read_exr(exr);
  EXPECT_EQ(img.width, 40u);
  EXPECT_EQ(img.height, 30u);
  ImageRGBA8 ldr = read_png(png);
  EXPECT_EQ(ldr.width, 40u);
  // The upper half of the sky scene's view is sky: bluish and not black.
  const float* top = &img.rgba[(2 * 40 + 20) * 4];
  EXPECT_GT(top[2], top[0]);
  EXPECT_GT(top[2], 0.f);
}

TEST(Cli, FisheyeLeavesTheCornersBlack) {
  TempDir dir;
  auto exr = dir / "fish.exr";
  ProcessResult r =
      shafts("render -o '" + exr.string() + "' --projection fisheye --width 33 --height 33", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  ImageRGBA32F img = read_exr(exr);
  EXPECT_EQ(img.rgba[0], 0.f);
  EXPECT_GT(img.rgba[(16 * 33 + 16) * 4 + 2], 0.f);  // zenith
}

TEST(Cli, BadArgumentsGiveOneLineAndNoOutput) {
  TempDir dir;
  auto exr = dir / "x.exr";
  for (const std::string& bad :
       {std::string("render -o '") + exr.string() + "' --width abc",
        std::string("render -o '") + exr.string() + "' --projection orthographic",
        std::string("render -o '") + exr.string() + "' --sun-altitude 91",
        std::string("render -o '") + exr.string() + "' --bogus", std::string("render --width 4"),
        std::string("frobnicate")}) {
    ProcessResult r = shafts(bad, dir);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_EQ(lines(r.err), 1u) << bad << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(exr)) << bad;
  }
  ProcessResult r = shafts(std::string("render -o '") + exr.string() + "' --width abc", dir);
  EXPECT_EQ(r.err, "shafts render: --width: expected an integer in [1, 16384], got 'abc'\n");
  // -o always writes EXR: a name ending in .png would hold EXR bytes.
  for (const char* name : {"x.png", "X.PNG"}) {
    ProcessResult png = shafts("render -o '" + (dir / name).string() + "'", dir);
    EXPECT_EQ(png.code, 2) << name;
    EXPECT_EQ(lines(png.err), 1u) << png.err;
    EXPECT_NE(png.err.find("--png"), std::string::npos) << png.err;
    EXPECT_FALSE(std::filesystem::exists(dir / name));
  }
  ProcessResult swapped =
      shafts("render -o '" + exr.string() + "' --png '" + (dir / "y.exr").string() + "'", dir);
  EXPECT_EQ(swapped.code, 2);
  EXPECT_FALSE(std::filesystem::exists(exr));
}

TEST(Cli, UnwritableOutputFailsCleanly) {
  TempDir dir;
  ProcessResult r =
      shafts("render -o '" + (dir / "missing" / "x.exr").string() + "' --width 8 --height 8", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "shafts render: output \"" + (dir / "missing" / "x.exr").string() +
                       "\": its directory does not exist\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
}

// The EXR and the PNG are all or nothing: when either cannot be written,
// neither is (an existing file keeps its bytes) and no temporary is left.
TEST(Cli, OutputsAreAllOrNothing) {
  namespace fs = std::filesystem;
  TempDir dir, out;
  const fs::path exr = out / "out.exr", png = out / "out.png";
  const std::string sky =
      "'" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/sky.gltf' --width 8 --height 8";
  auto only_files_are = [&](std::set<std::string> names, const std::string& what) {
    std::set<std::string> found;
    for (const auto& e : fs::directory_iterator(out.path)) found.insert(e.path().filename());
    EXPECT_EQ(found, names) << what;
  };
  // The PNG's folder does not exist: refused before rendering.
  ProcessResult r = shafts("render " + sky + " -o '" + exr.string() + "' --png '" +
                               (out / "missing" / "out.png").string() + "'",
                           dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "shafts render: output \"" + (out / "missing" / "out.png").string() +
                       "\": its directory does not exist\n");
  only_files_are({}, "PNG folder missing");
  // The PNG is a folder; the EXR exists and keeps its bytes.
  fs::create_directory(out / "adir");
  std::ofstream(exr) << "old";
  r = shafts("render " + sky + " -o '" + exr.string() + "' --png '" + (out / "adir").string() + "'",
             dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "shafts render: output \"" + (out / "adir").string() + "\": is a directory\n");
  EXPECT_EQ(slurp(exr), "old");
  only_files_are({"adir", "out.exr"}, "PNG is a folder");
  // A failure after both images are written (the intermediates' folder is a
  // file): neither replaces its target.
  std::ofstream(out / "afile") << "x";
  r = shafts("render " + sky + " -o '" + exr.string() + "' --png '" + png.string() +
                 "' --dump-intermediates '" + (out / "afile").string() + "'",
             dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lines(r.err), 1u) << r.err;
  EXPECT_EQ(slurp(exr), "old");
  only_files_are({"adir", "afile", "out.exr"}, "late failure");
  // And when all is well, both.
  r = shafts("render " + sky + " -o '" + exr.string() + "' --png '" + png.string() + "'", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_exr(exr).width, 8u);
  EXPECT_EQ(read_png(png).width, 8u);
  only_files_are({"adir", "afile", "out.exr", "out.png"}, "success");
}

TEST(Cli, HelpListsEveryOptionWithItsDefault) {
  TempDir dir;
  ProcessResult r = shafts("render --help", dir);
  ASSERT_EQ(r.code, 0);
  for (const char* opt :
       {"--output", "--png", "--width", "--height", "--projection", "--fov", "--camera-altitude",
        "--sun-altitude", "--sun-azimuth", "--validate", "--device"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
  EXPECT_NE(r.out.find("(default: 640 or the scene's)"), std::string::npos);
  EXPECT_EQ(shafts("--version", dir).code, 0);
  for (const char* sub : {"render", "graph", "devices", "bench"}) {
    ProcessResult v = shafts(std::string(sub) + " --version", dir);
    EXPECT_EQ(v.code, 0) << sub;
    EXPECT_EQ(v.out.rfind("shafts ", 0), 0u) << sub << ": " << v.out;
    EXPECT_EQ(shafts(std::string(sub) + " --help", dir).code, 0) << sub;
  }
  EXPECT_EQ(shafts("--help", dir).code, 0);
}

// Every setting of the registry (engine/app/settings.h) is an option of each
// command that makes a frame, and each sweepable one an option of the bench,
// with its default.
TEST(Cli, EveryFrameCommandTakesEverySetting) {
  TempDir dir;
  std::vector<std::string> commands = {"render", "graph"};
  if (shafts("view --help", dir).code == 0) commands.push_back("view");
  for (const std::string& command : commands) {
    ProcessResult r = shafts(command + " --help", dir);
    ASSERT_EQ(r.code, 0) << command;
    for (const Setting& s : frame_settings())
      EXPECT_NE(r.out.find(std::string("  ") + s.option + (*s.value_name ? " " : "")),
                std::string::npos)
          << command << " " << s.option;
  }
  ProcessResult bench = shafts("bench --help", dir);
  ASSERT_EQ(bench.code, 0);
  for (const Setting& s : frame_settings()) {
    if (!*s.sweep.option) continue;
    EXPECT_NE(bench.out.find(std::string("  ") + s.sweep.option + " " + s.sweep.value_name),
              std::string::npos)
        << s.sweep.option;
  }
}

// `shafts --help` and each subcommand's help end with "See DOCUMENT.", a file
// of the source tree: the reference of what the help lists in one line each.
TEST(Cli, EveryHelpEndsWithItsDocument) {
  TempDir dir;
  ProcessResult top = shafts("--help", dir);
  ASSERT_EQ(top.code, 0);
  std::vector<std::string> helps = {""};
  std::istringstream lines_of(top.out.substr(top.out.find("commands:\n") + 10));
  for (std::string line; std::getline(lines_of, line) && !line.empty();)
    helps.push_back(line.substr(2, line.find_first_of(" ", 2) - 2));
  for (const std::string& sub : helps) {
    ProcessResult h = shafts(sub + " --help", dir);
    ASSERT_EQ(h.code, 0) << sub;
    const size_t at = h.out.rfind("\nSee ");
    ASSERT_NE(at, std::string::npos) << sub << ": " << h.out;
    const std::string last = h.out.substr(at + 1);
    ASSERT_GT(last.size(), 6u);
    EXPECT_EQ(last.substr(last.size() - 2), ".\n") << sub << ": " << last;
    const std::string document = last.substr(4, last.size() - 6);
    EXPECT_TRUE(
        std::filesystem::is_regular_file(std::filesystem::path(SHAFTS_SOURCE_DIR) / document))
        << sub << ": " << document;
  }
}

// Every subcommand `shafts --help` lists takes --help and --version, wherever
// they are on the line (even after a bad option), prints them to stdout
// without colour (only batch's progress bar has any; see
// Batch.ProgressBarOnATerminalRespectsNoColor), and exits 0.
TEST(Cli, EverySubcommandTakesHelpAndVersionAnywhere) {
  TempDir dir;
  ProcessResult top = shafts("--help", dir);
  ASSERT_EQ(top.code, 0);
  std::vector<std::string> commands;
  std::istringstream lines_of(top.out.substr(top.out.find("commands:\n") + 10));
  for (std::string line; std::getline(lines_of, line) && !line.empty();)
    commands.push_back(line.substr(2, line.find_first_of(" ", 2) - 2));
  EXPECT_GE(commands.size(), 6u) << top.out;
  for (const std::string& sub : commands) {
    for (const std::string& args : {sub + " --help", sub + " -h", sub + " --bogus --help"}) {
      ProcessResult h = shafts(args, dir);
      EXPECT_EQ(h.code, 0) << args << ": " << h.err;
      EXPECT_EQ(h.out.rfind("usage: shafts " + sub, 0), 0u) << args << ": " << h.out;
      EXPECT_NE(h.out.find("--version"), std::string::npos) << args;
      EXPECT_EQ(h.out.find('\x1b'), std::string::npos) << args;
      EXPECT_EQ(h.err, "") << args;
    }
    for (const std::string& args : {sub + " --version", sub + " --width 3 --version"}) {
      ProcessResult v = shafts(args, dir);
      EXPECT_EQ(v.code, 0) << args << ": " << v.err;
      EXPECT_EQ(v.out, "shafts " + std::string(SHAFTS_VERSION) + "\n") << args;
      EXPECT_EQ(v.err, "") << args;
    }
  }
}

TEST(Cli, GraphPrintsTheSkyFrameAndItsSteadyState) {
  TempDir dir;
  const std::string sky = "graph '" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/sky.gltf'";
  ProcessResult first = shafts(sky, dir);
  ASSERT_EQ(first.code, 0) << first.err;
  for (const char* pass :
       {"gsun (compute)", "sky_integrate (graphics)", "sky (graphics)", "output (compute)"})
    EXPECT_NE(first.out.find(pass), std::string::npos) << pass << "\n" << first.out;
  EXPECT_NE(first.out.find("barrier 'hdr'"), std::string::npos);
  ProcessResult steady = shafts(sky + " --steady", dir);
  ASSERT_EQ(steady.code, 0) << steady.err;
  EXPECT_EQ(steady.out.find("sky_integrate"), std::string::npos) << steady.out;
  EXPECT_NE(
      steady.out.find("sky_dome_rayleigh  R16G16B16A16_SFLOAT  128x256  imported (contents kept)"),
      std::string::npos)
      << steady.out;
  ProcessResult dot = shafts(sky + " --dot", dir);
  EXPECT_EQ(dot.out.rfind("digraph", 0), 0u);
}

// A steady frame of a terrain scene keeps the shadow map as well as the sky's
// tables: their passes are left out, the map is imported with its contents.
TEST(Cli, GraphSteadyLeavesOutTheShadowMapAndTheSkyPasses) {
  TempDir dir;
  const std::string valley = "graph '" + std::string(SHAFTS_SOURCE_DIR) +
                             "/scenes/valley.gltf' --width 64 --height 36 --shadow-map-size 256";
  const char* kept[] = {"gsun (compute)", "sky_integrate (graphics)", "shadow_map (graphics)"};
  ProcessResult first = shafts(valley, dir);
  ASSERT_EQ(first.code, 0) << first.err;
  for (const char* pass : kept) EXPECT_NE(first.out.find(pass), std::string::npos) << pass;
  ProcessResult steady = shafts(valley + " --steady", dir);
  ASSERT_EQ(steady.code, 0) << steady.err;
  for (const char* pass : kept)
    EXPECT_EQ(steady.out.find(pass), std::string::npos) << pass << "\n" << steady.out;
  EXPECT_NE(steady.out.find("terrain (graphics)"), std::string::npos) << steady.out;
  EXPECT_NE(steady.out.find("shadow_map  D32_SFLOAT  256x256  imported (contents kept)  exported "
                            "as DepthSampledFragment"),
            std::string::npos)
      << steady.out;
}

TEST(Cli, BadSceneFilesGiveOneLineNamingFileAndFieldAndNoOutput) {
  TempDir dir;
  auto exr = dir / "out.exr", png = dir / "out.png";
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  // A scene whose raw volume is shorter than its dims say.
  std::ofstream(dir / "short.raw", std::ios::binary) << std::string(100, '\x10');
  std::string short_volume = write("short.gltf", R"({"asset": {"version": "2.0"}, "scene": 0,
    "extensionsUsed": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [{"type": "directional"}]}},
    "scenes": [{"nodes": [0, 1, 2]}],
    "nodes": [{"camera": 0}, {"extensions": {"KHR_lights_punctual": {"light": 0}}},
              {"extras": {"shafts": {"volume":
      {"uri": "short.raw", "dims": [8, 8, 8], "type": "uint8", "density_scale": 0.01}}}}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}]})");
  struct Case {
    std::string file, expect;
  } cases[] = {
      {(dir / "missing.gltf").string(), "missing.gltf"},
      {write("broken.gltf", "{ not json"), "broken.gltf"},
      {short_volume, "short.gltf"},
  };
  for (const Case& c : cases) {
    ProcessResult r = shafts(
        "render '" + c.file + "' -o '" + exr.string() + "' --png '" + png.string() + "'", dir);
    EXPECT_EQ(r.code, 1) << c.file;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(exr));
    EXPECT_FALSE(std::filesystem::exists(png));
  }
  ProcessResult r = shafts("render '" + short_volume + "' -o '" + exr.string() + "'", dir);
  EXPECT_NE(r.err.find("volume"), std::string::npos) << "names the field: " << r.err;
}

// scenes/README.md, "Bad input": a uri naming a file outside the scene's
// directory is refused by name, with exit code 1 and no output.
TEST(Cli, SceneUriLeavingTheSceneDirectoryIsOneLineAndExitCode1) {
  TempDir dir;
  namespace fs = std::filesystem;
  auto exr = dir / "out.exr";
  fs::create_directories(dir / "scenes");
  std::ofstream(dir / "t.bin", std::ios::binary) << std::string(12, '\0');
  const fs::path scene = dir / "scenes" / "x.gltf";
  std::ofstream(scene) << R"({"asset": {"version": "2.0"},
    "buffers": [{"uri": "../t.bin", "byteLength": 12}]})";
  ProcessResult r = shafts("render '" + scene.string() + "' -o '" + exr.string() + "'", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "shafts render: " + scene.string() +
                       ": buffers[0].uri: path leaves the scene's directory\n");
  EXPECT_FALSE(fs::exists(exr));
}

// A scene file name (or an argument) with a newline or an escape in it: the
// message stays one line, the bytes escaped.
TEST(Cli, ControlBytesInNamesAreEscapedInTheOneLineMessage) {
  TempDir dir;
  auto exr = dir / "out.exr";
  const std::string name = (dir / "a\nb\x1b.gltf").string();
  ProcessResult r = shafts("render '" + name + "' -o '" + exr.string() + "'", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err,
            "shafts render: " + (dir / "a\\x0ab\\x1b.gltf").string() + ": file: does not exist\n");
  EXPECT_FALSE(std::filesystem::exists(exr));
  r = shafts("render -o '" + exr.string() + "' --width '4\n2'", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "shafts render: --width: expected an integer in [1, 16384], got '4\\x0a2'\n");
}

TEST(Cli, RendersTheValleySceneWithOverrides) {
  TempDir dir;
  auto exr = dir / "valley.exr";
  ProcessResult r =
      shafts("render '" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf' -o '" +
                 exr.string() + "' --width 64 --height 36 --sun-altitude 20",
             dir);
  ASSERT_EQ(r.code, 0) << r.err;
  ImageRGBA32F img = read_exr(exr);
  EXPECT_EQ(img.width, 64u);
  EXPECT_EQ(img.height, 36u);
}

TEST(Cli, GraphJsonAndIntermediatesDump) {
  TempDir dir;
  ProcessResult js =
      shafts("graph '" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf' --json", dir);
  ASSERT_EQ(js.code, 0) << js.err;
  EXPECT_NE(js.out.find("\"name\": \"shadow_map\", \"type\": \"graphics\""), std::string::npos)
      << js.out;
  auto out = dir / "dump";
  ProcessResult r =
      shafts("render '" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf' -o '" +
                 (dir / "v.exr").string() + "' --width 48 --height 27 --dump-intermediates '" +
                 out.string() + "'",
             dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"01_gsun_gsun_table.exr", "03_shadow_map_shadow_map.exr", "05_terrain_depth.exr"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  // The terrain pass's depth is reverse-Z: the nearest terrain is nearer 1 than the sky's 0.
  ImageRGBA32F depth = read_exr(out / "05_terrain_depth.exr");
  EXPECT_EQ(depth.width, 48u);
  float top = depth.rgba[0], bottom = depth.rgba[(47 * 1 + 26 * 48) * 4];
  EXPECT_EQ(top, 0.f);
  EXPECT_GT(bottom, 0.f);
}

// The graph's memory: sizes, lifetimes and blocks in the text and the JSON;
// --aliasing off keeps the comparison but gives every image its own memory;
// --image-format overrides a named image, and a bad one is one line.
TEST(Cli, GraphShowsMemoryAliasingAndFormatOverrides) {
  TempDir dir;
  const std::string valley = "'" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf'";
  ProcessResult on = shafts("graph " + valley, dir);
  ASSERT_EQ(on.code, 0) << on.err;
  EXPECT_NE(on.out.find("memory (sizes the device asks for):\n  block 0: "), std::string::npos)
      << on.out;
  EXPECT_NE(on.out.find("  transient: "), std::string::npos);
  EXPECT_NE(on.out.find("shafts_shielded  R16G16B16A16_SFLOAT  960x540 (output x1)  "),
            std::string::npos);
  ProcessResult off = shafts("graph " + valley + " --aliasing off", dir);
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_EQ(off.out.find("block 0"), std::string::npos) << off.out;
  EXPECT_NE(off.out.find("; aliasing is off\n"), std::string::npos);
  ProcessResult js =
      shafts("graph " + valley + " --json --image-format shafts_shielded=R32G32B32A32_SFLOAT", dir);
  ASSERT_EQ(js.code, 0) << js.err;
  nlohmann::json j = nlohmann::json::parse(js.out);
  EXPECT_TRUE(j["memory"]["aliasing"].get<bool>());
  EXPECT_LT(j["memory"]["aliased_transient_bytes"].get<uint64_t>(),
            j["memory"]["transient_bytes"].get<uint64_t>());
  bool found = false;
  for (const auto& img : j["images"])
    if (img["name"] == "shafts_shielded") {
      found = true;
      EXPECT_EQ(img["format"], "R32G32B32A32_SFLOAT");
      EXPECT_EQ(img["declared_format"], "R16G16B16A16_SFLOAT");
      EXPECT_GT(img["bytes"].get<uint64_t>(), 0u);
    }
  EXPECT_TRUE(found);
  for (const std::string& bad :
       {std::string("--image-format shafts_shielded"),
        std::string("--image-format shafts_shielded=RGBA32F"), std::string("--aliasing maybe")}) {
    ProcessResult r = shafts("graph " + valley + " " + bad, dir);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_EQ(lines(r.err), 1u) << bad << ": " << r.err;
  }
  ProcessResult refused =
      shafts("graph " + valley + " --image-format hdr=R32G32B32A32_SFLOAT", dir);
  EXPECT_NE(refused.code, 0);
  EXPECT_EQ(lines(refused.err), 1u) << refused.err;
  EXPECT_NE(refused.err.find("image 'hdr' cannot be R32G32B32A32_SFLOAT"), std::string::npos)
      << refused.err;
}

// Without a SCENE, render (and graph) use scenes/valley.gltf;
// from any folder it is found in the source tree of the binary's build
// (through the build's shafts-source-tree file, wherever the build is).
TEST(Cli, TheDefaultSceneIsTheValley) {
  TempDir dir;
  const std::string valley = "'" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf'";
  const std::string size = " --width 48 --height 27";
  ProcessResult a =
      shafts("render -o '" + (dir / "default.exr").string() + "'" + size, dir, dir.path);
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.err, "");
  ProcessResult b =
      shafts("render " + valley + " -o '" + (dir / "valley.exr").string() + "'" + size, dir);
  ASSERT_EQ(b.code, 0) << b.err;
  ImageRGBA32F da = read_exr(dir / "default.exr"), vb = read_exr(dir / "valley.exr");
  EXPECT_EQ(da.width, 48u);
  EXPECT_EQ(da.rgba, vb.rgba);
  ProcessResult g = shafts("graph", dir, dir.path), gv = shafts("graph " + valley, dir);
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_EQ(g.err, "");
  EXPECT_EQ(g.out, gv.out);
  EXPECT_NE(g.out.find("shadow_map (graphics)"), std::string::npos) << g.out;
}

// scenes/valley.gltf in the working directory comes first (here: the sky
// under that name).
TEST(Cli, TheDefaultSceneInTheWorkingDirectoryComesFirst) {
  namespace fs = std::filesystem;
  TempDir dir, cwd;
  fs::create_directory(cwd / "scenes");
  fs::copy_file(fs::path(SHAFTS_SOURCE_DIR) / "scenes" / "sky.gltf",
                cwd / "scenes" / "valley.gltf");
  ProcessResult g = shafts("graph", dir, cwd.path);
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_EQ(g.err, "");
  EXPECT_EQ(g.out,
            shafts("graph '" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/sky.gltf'", dir).out);
}

// A binary with no scenes/valley.gltf in its working directory or above it
// renders the built-in sky and says so in one line.
TEST(Cli, WithoutTheDefaultSceneRenderSaysSoAndRendersTheSky) {
  namespace fs = std::filesystem;
  TempDir dir, alone;
  fs::copy_file(SHAFTS_BINARY, alone / "shafts");
  fs::permissions(alone / "shafts", fs::perms::owner_exec, fs::perm_options::add);
  const std::string note =
      ": no SCENE and no default scenes/valley.gltf (in the working directory, the installed "
      "data or the source tree): rendering the built-in sky\n";
  ProcessResult r =
      shafts("render -o '" + (alone / "sky.exr").string() + "' --width 16 --height 12", dir,
             alone.path, alone / "shafts");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "shafts render" + note);
  EXPECT_EQ(read_exr(alone / "sky.exr").width, 16u);
  ProcessResult g = shafts("graph", dir, alone.path, alone / "shafts");
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_EQ(g.err, "shafts graph" + note);
  EXPECT_NE(g.out.find("sky_integrate (graphics)"), std::string::npos) << g.out;
  EXPECT_EQ(g.out.find("shadow_map"), std::string::npos) << g.out;
}

// --slices, --cloud-slices and --method take precedence over the
// scene's shaft_slices, cloud_slices and method. A copy of cumulus whose
// settings say 7, 5, fullvolume, rendered with --slices 20 --cloud-slices 9
// --method subtract, is the image of a copy whose settings say 20, 9, subtract
// (and not the image of its own settings).
TEST(Cli, SliceAndMethodOptionsOverrideTheScene) {
  namespace fs = std::filesystem;
  TempDir dir;
  const fs::path scenes = fs::path(SHAFTS_SOURCE_DIR) / "scenes";
  for (const char* data : {"terrain.bin", "cumulus.raw"})
    fs::create_symlink(scenes / data, dir / data);
  nlohmann::json gltf = nlohmann::json::parse(slurp(scenes / "cumulus.gltf"));
  auto write = [&](const std::string& name, int shaft_slices, int cloud_slices,
                   const std::string& method) {
    nlohmann::json g = gltf;
    g["scenes"][0]["extras"]["shafts"]["render"] = {{"width", 32},
                                                    {"height", 18},
                                                    {"shaft_slices", shaft_slices},
                                                    {"cloud_slices", cloud_slices},
                                                    {"method", method}};
    std::ofstream(dir / name) << g.dump();
    return "'" + (dir / name).string() + "'";
  };
  const std::string scene = write("scene.gltf", 7, 5, "fullvolume");
  const std::string wanted = write("wanted.gltf", 20, 9, "subtract");
  auto render = [&](const std::string& args, const std::string& out) {
    ProcessResult r = shafts("render " + args + " -o '" + (dir / out).string() + "'", dir);
    EXPECT_EQ(r.code, 0) << args << ": " << r.err;
    return read_exr(dir / out).rgba;
  };
  std::vector<float> overridden =
      render(scene + " --slices 20 --cloud-slices 9 --method subtract", "overridden.exr");
  EXPECT_EQ(overridden, render(wanted, "wanted.exr"));
  EXPECT_NE(overridden, render(scene, "scene.exr"));
  // Each option alone wins too, as the graph shows for the method.
  ProcessResult g = shafts("graph " + scene + " --method raymarch", dir);
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_NE(g.out.find("shafts_raymarch"), std::string::npos) << g.out;
  EXPECT_EQ(g.out.find("fullvolume"), std::string::npos) << g.out;
}

// --shaft-density (I_v at the real density, the default, or the paper's
// constant one; measured in the README) changes the subtract image and
// nothing else's; a bad value is a usage error.
// valley at 32 x 18 with `args`, rendered into dir/out; its pixels.
std::vector<float> render_valley(const TempDir& dir, const std::string& args,
                                 const std::string& out) {
  const std::string valley = "'" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf'";
  ProcessResult r = shafts(
      "render " + valley + " --width 32 --height 18 " + args + " -o '" + (dir / out).string() + "'",
      dir);
  EXPECT_EQ(r.code, 0) << args << ": " << r.err;
  return read_exr(dir / out).rgba;
}

TEST(Cli, ShaftDensityOptionSelectsIv) {
  TempDir dir;
  const std::string valley = "'" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf'";
  auto render = [&](const std::string& args, const std::string& out) {
    return render_valley(dir, args, out);
  };
  std::vector<float> local = render("--method subtract32", "l.exr");
  EXPECT_EQ(local, render("--method subtract32 --shaft-density local", "l2.exr"));
  EXPECT_NE(local, render("--method subtract32 --shaft-density constant", "c.exr"));
  // The full-volume baseline always uses the real density.
  EXPECT_EQ(render("--method fullvolume", "f.exr"),
            render("--method fullvolume --shaft-density local", "f2.exr"));
  ProcessResult bad = shafts(
      "render " + valley + " --shaft-density sometimes -o '" + (dir / "x.exr").string() + "'", dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(lines(bad.err), 1u) << bad.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
}

// Interleaved slab offsets are the default for subtract and subtract32; the
// midpoints are the paper's. subtract_inplace and fullvolume have no sum to
// blur and keep the midpoints whatever the option says.
TEST(Cli, SliceOffsetsOptionSelectsTheSampling) {
  TempDir dir;
  const std::string valley = "'" + std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf'";
  auto render = [&](const std::string& args, const std::string& out) {
    return render_valley(dir, args, out);
  };
  std::vector<float> interleaved = render("", "i.exr");
  EXPECT_EQ(interleaved, render("--slice-offsets interleaved", "i2.exr"));
  EXPECT_NE(interleaved, render("--slice-offsets midpoint", "m.exr"));
  EXPECT_EQ(render("--method fullvolume", "f.exr"),
            render("--method fullvolume --slice-offsets midpoint", "f2.exr"));
  ProcessResult bad = shafts(
      "render " + valley + " --slice-offsets random -o '" + (dir / "x.exr").string() + "'", dir);
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(lines(bad.err), 1u) << bad.err;
}

// bench's sweep options take comma lists (engine/app/cli.h, parse_list): an
// empty item, an item that is not a value of the option and a value given
// twice are each one line naming the option, exit code 2, before any device.
TEST(Cli, BenchListOptionsRefuseEmptyUnknownAndRepeatedItems) {
  TempDir dir;
  const std::pair<std::string, std::string> cases[] = {
      {"--slice-offsets midpoint,random",
       "--slice-offsets: expected one of interleaved|midpoint, got 'random'"},
      {"--slice-offsets midpoint,,interleaved",
       "--slice-offsets: an empty item in 'midpoint,,interleaved'"},
      {"--slice-offsets interleaved,interleaved", "--slice-offsets: 'interleaved' is given twice"},
      {"--epipolar-trees off,on,", "--epipolar-trees: an empty item in 'off,on,'"},
      {"--epipolar-trees on,on", "--epipolar-trees: 'on' is given twice"},
      {"--shaft-culling on,maybe", "--shaft-culling: expected one of on|off, got 'maybe'"},
      {"--shaft-culling off,off", "--shaft-culling: 'off' is given twice"},
      {"--shaft-scale 1,0.5,0.50", "--shaft-scale: '0.50' is given twice"},
      {"--shaft-scale ,1", "--shaft-scale: an empty item in ',1'"},
      {"--methods subtract,subtract", "--methods: 'subtract' is given twice"},
      {"--slices 16,,32", "--slices: an empty item in '16,,32'"},
  };
  for (const auto& [args, message] : cases) {
    ProcessResult r = shafts("bench " + args, dir);
    EXPECT_EQ(r.code, 2) << args;
    EXPECT_EQ(r.err, "shafts bench: " + message + "\n") << args;
  }
}

TEST(Cli, DevicesListsLavapipeOrAGpu) {
  TempDir dir;
  ProcessResult r = shafts("devices", dir);
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("0: "), std::string::npos) << r.out;
}

}  // namespace
}  // namespace shafts
