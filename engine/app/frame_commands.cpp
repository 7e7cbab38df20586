#include "engine/app/frame_commands.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>

#include "engine/app/cli.h"
#include "engine/app/settings.h"
#include "engine/app/source_tree.h"
#include "engine/core/image_io.h"
#include "engine/frame/renderer.h"
#include "engine/vk/device.h"
#ifdef SHAFTS_HAVE_VIEWER
#include "engine/app/viewer.h"
#endif

namespace shafts {
namespace {

// The scene `render`, `graph` and `view` use without a SCENE argument:
// scenes/valley.gltf in the working directory, else in the installed data
// (<prefix>/share/shafts), else in the source tree the binary was built from
// (engine/app/source_tree.h), as the viewer finds glsl/ and the bench
// bench/plot.py. No machine's path is compiled in.
constexpr const char* kDefaultScene = "scenes/valley.gltf";

std::optional<std::filesystem::path> find_default_scene() {
  return find_data_file(kDefaultScene);  // engine/app/source_tree.h
}

// The scene file a command renders: its SCENE argument, else the default
// valley, else none (the built-in sky), said in one line on stderr.
std::optional<std::string> scene_argument(const std::vector<std::string>& positional,
                                          const char* command) {
  if (!positional.empty()) return positional[0];
  if (auto found = find_default_scene()) return found->string();
  std::cerr << "shafts " << command << ": no SCENE and no default " << kDefaultScene
            << " (in the working directory, the installed data or the source tree): rendering the "
               "built-in sky\n";
  return std::nullopt;
}

// An output file's folder must exist and the file must not be a folder:
// checked before rendering, in the writers' words (image_io.h).
void check_output_path(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  std::string problem;
  if (out.filename().empty() || fs::is_directory(out, ec))
    problem = "is a directory";
  else if (!fs::exists(dir, ec))
    problem = "its directory does not exist";
  else if (!fs::is_directory(dir, ec))
    problem = "its directory is not a directory";
  else if (::access(dir.c_str(), W_OK) != 0)
    problem = "its directory is not writable: " + std::string(std::strerror(errno));
  if (!problem.empty()) throw std::runtime_error("output \"" + out.string() + "\": " + problem);
}

// Files written under temporary names beside their targets (dot-prefixed, so
// globs like *.exr skip them), renamed over the targets by commit(); removed
// if commit() is never reached.
class StagedOutputs {
 public:
  StagedOutputs() = default;
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  ~StagedOutputs() {
    std::error_code ec;
    for (const auto& [temporary, target] : files_) std::filesystem::remove(temporary, ec);
  }
  // The temporary to write `target` to.
  std::filesystem::path add(const std::filesystem::path& target) {
    std::filesystem::path t = target;
    t.replace_filename("." + target.filename().string() + ".partial." + std::to_string(getpid()));
    files_.emplace_back(t, target);
    return t;
  }
  void commit() {
    for (const auto& [temporary, target] : files_)
      if (std::rename(temporary.c_str(), target.c_str()) != 0)
        throw std::runtime_error(
            "\"" + target.string() +
            "\": cannot rename the written image over it: " + std::strerror(errno));
    files_.clear();
  }

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> files_;
};

}  // namespace

int run_render(const std::vector<std::string>& args) {
  cli::Command c{"render",
                 "Render a frame to an EXR (linear radiance) and optionally a PNG.\n"
                 "SCENE is a glTF scene (scenes/README.md); without it, scenes/valley.gltf\n"
                 "in the working directory, else in the installed data (PREFIX/share/shafts),\n"
                 "else in the source tree the binary was built from, else the built-in sky\n"
                 "(said on stderr). The outputs are all or nothing: a failed run leaves\n"
                 "neither file changed.",
                 "[SCENE]",
                 1,
                 {},
                 {}};
  SettingValues f;
  DeviceOptions device;
  std::string out_exr, out_png, dump_dir;
  c.options.push_back({"--output", "-o", "OUT.exr", "EXR file to write (half-float RGBA, linear)",
                       "", [&](const std::string& v) { out_exr = v; }});
  c.options.push_back({"--png", "", "OUT.png", "also write a tonemapped 8-bit sRGB PNG", "",
                       [&](const std::string& v) { out_png = v; }});
  c.options.push_back(
      {"--dump-intermediates", "", "DIR",
       "also write every image of the frame as EXR, named after the pass that wrote it", "",
       [&](const std::string& v) { dump_dir = v; }});
  add_frame_options(c, f, device);
  c.see_also = "engine/app/README.md";
  if (!cli::parse(c, args)) return 0;
  if (out_exr.empty()) throw cli::UsageError("-o OUT.exr is required");
  // -o writes EXR whatever the name says: an image viewer opening out.png
  // would find EXR bytes in it.
  auto ends_with = [](std::string name, const char* ext) {
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char ch) { return char(std::tolower(ch)); });
    return name.size() >= 4 && name.compare(name.size() - 4, 4, ext) == 0;
  };
  if (ends_with(out_exr, ".png"))
    throw cli::UsageError("-o " + out_exr + ": -o writes an EXR file; for a PNG give --png " +
                          out_exr + " (with -o OUT.exr)");
  if (!out_png.empty() && ends_with(out_png, ".exr"))
    throw cli::UsageError("--png " + out_png + ": --png writes a PNG file; the EXR is -o");
  // The scene is loaded and checked, and the outputs' folders too, before a
  // device exists: bad input fails fast, and without a device.
  FrameSpec spec = make_frame_spec(f, scene_argument(c.positional, "render"));
  std::vector<std::filesystem::path> outputs{out_exr};
  if (!out_png.empty()) outputs.push_back(out_png);
  for (const std::filesystem::path& out : outputs) check_output_path(out);
  Renderer r(device);
  RecordOptions ro;
  ro.read_back_intermediates = !dump_dir.empty();
  RenderResult res = r.render(spec, ro);
  // All or nothing: both images are written to temporaries beside their
  // targets, and renamed over them only when both (and the intermediates)
  // are written.
  StagedOutputs staged;
  write_exr(staged.add(out_exr), res.hdr);
  if (!out_png.empty())
    write_png_rgba8(staged.add(out_png), res.ldr.width, res.ldr.height, res.ldr.rgba);
  if (!dump_dir.empty()) {
    std::filesystem::create_directories(dump_dir);
    for (const IntermediateImage& im : res.intermediates)
      write_exr(std::filesystem::path(dump_dir) / (im.file_stem + ".exr"),
                {im.width, im.height, im.rgba});
  }
  staged.commit();
  return 0;
}

int run_graph(const std::vector<std::string>& args) {
  cli::Command c{"graph",   "Print the compiled render graph of the frame `render` would make.",
                 "[SCENE]", 1,
                 {},        {}};
  SettingValues f;
  DeviceOptions device;
  bool dot = false, steady = false, json = false;
  c.options.push_back({"--dot", "", "", "print Graphviz DOT instead of text", "",
                       [&](const std::string&) { dot = true; }});
  c.options.push_back({"--json", "", "", "print JSON instead of text (for tools)", "",
                       [&](const std::string&) { json = true; }});
  c.options.push_back(
      {"--steady", "", "",
       "print a steady frame: every persistent image (the sky's tables, the terrain's "
       "shadow map) kept from the frame before, so their passes are left out",
       "", [&](const std::string&) { steady = true; }});
  add_frame_options(c, f, device);
  c.see_also = "engine/app/README.md";
  if (!cli::parse(c, args)) return 0;
  FrameSpec spec = make_frame_spec(f, scene_argument(c.positional, "graph"));
  Renderer r(device);
  if (steady) r.render(spec);
  std::cout << r.graph_text(spec, json  ? Renderer::GraphFormat::Json
                                  : dot ? Renderer::GraphFormat::Dot
                                        : Renderer::GraphFormat::Text);
  return 0;
}

int run_devices(const std::vector<std::string>& args) {
  cli::Command c{"devices", "List the Vulkan devices (index: name [type] API, driver).", "", 0, {},
                 {}};
  c.see_also = "README.md";
  if (!cli::parse(c, args)) return 0;
  for (const std::string& d : list_devices()) std::cout << d << "\n";
  return 0;
}

#ifdef SHAFTS_HAVE_VIEWER
int run_view(const std::vector<std::string>& args) {
  cli::Command c{"view", "Open the interactive viewer.", "[SCENE]", 1, {}, {}};
  SettingValues f;
  DeviceOptions device;
  ViewerOptions v;
  c.options.push_back({"--frames", "", "N",
                       "run N frames (a still view's frames show it again), then exit; the "
                       "last is at full resolution",
                       "until closed", [&](const std::string& s) {
                         v.frames = uint32_t(cli::parse_int("--frames", s, 1, 1000000));
                       }});
  c.options.push_back({"--screenshot", "", "OUT.png",
                       "save the last frame as OUT.png and OUT.exr (with --frames)", "",
                       [&](const std::string& s) { v.screenshot = s; }});
  c.options.push_back({"--capture-window", "", "OUT.png",
                       "save the last presented window image, UI included (with --frames)", "",
                       [&](const std::string& s) { v.capture_window = s; }});
  c.options.push_back({"--script", "", "STEPS",
                       "scripted input, e.g. 'w:10; mouse:40,-15; sun:20,45; key:F1'", "",
                       [&](const std::string& s) { v.script = s; }});
  c.options.push_back({"--glsl", "", "DIR|off", "shader sources watched for hot reload",
                       "./glsl, else the installed or the source tree's; off with --frames",
                       [&](const std::string& s) { v.glsl_dir = s; }});
  c.options.push_back(
      {"--scale", "", "S", "full render resolution over window resolution", "1",
       [&](const std::string& s) { v.scale = cli::parse_double("--scale", s, 0.05, 4); }});
  c.options.push_back(
      {"--frame-budget", "", "MS",
       "while the view moves, render at the largest reduced scale (down to 1/8) predicted to "
       "take at most MS per frame, shown upscaled; when it is still, render once at full "
       "resolution; 0: always full resolution",
       "100", [&](const std::string& s) {
         v.frame_budget_ms = cli::parse_double("--frame-budget", s, 0, 1e6);
       }});
  c.options.push_back(
      {"--speed", "", "M/S", "fly speed", "the terrain's size / 20 s",
       [&](const std::string& s) { v.speed = cli::parse_double("--speed", s, 0.01, 1e6); }});
  c.options.push_back({"--no-vsync", "", "", "present without waiting for vertical sync", "",
                       [&](const std::string&) { v.vsync = false; }});
  c.options.push_back({"--hide-ui", "", "", "start with the controls hidden (F1 shows them)", "",
                       [&](const std::string&) { v.show_ui = false; }});
  add_frame_options(c, f, device);
  c.see_also = "engine/app/README.md";
  if (!cli::parse(c, args)) return 0;
  if ((!v.screenshot.empty() || !v.capture_window.empty()) && v.frames == 0)
    throw cli::UsageError("--screenshot and --capture-window need --frames N");
  try {
    (void)parse_view_script(v.script);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(e.what());
  }
  v.terrain = !f.count("terrain");
  v.clouds = !f.count("clouds");
  FrameSpec spec = make_frame_spec(f, scene_argument(c.positional, "view"), false);
  return run_viewer(std::move(spec), device, v);
}
#endif

}  // namespace shafts
