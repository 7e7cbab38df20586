// shafts: the command line. Subcommands: render, graph, devices.
// Exit codes (README): 0 success; 1 the work failed (bad input file, device
// error); 2 bad command line; 3 validation messages were reported.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <optional>

#include "bench/bench.h"
#include "engine/batch.h"
#include "engine/cli.h"
#include "engine/device.h"
#include "engine/graph.h"
#include "engine/image_io.h"
#include "engine/renderer.h"

namespace shafts {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Settings shared by render and graph: what frame to make. Unset options
// keep the scene's values (or the defaults of the sky without a scene).
struct FrameOptions {
  std::optional<uint32_t> width, height;
  std::string projection = "perspective";
  std::optional<double> fov_deg;
  std::optional<double> camera_altitude;
  std::optional<double> sun_altitude_deg, sun_azimuth_deg;
  double exposure = 8.0;
  std::string device;
  bool validate = false;
};

void add_frame_options(cli::Command& c, FrameOptions& f) {
  using cli::parse_double;
  using cli::parse_int;
  c.options.push_back(
      {"--width", "", "W", "output width in pixels", "640 or the scene's",
       [&](const std::string& v) { f.width = uint32_t(parse_int("--width", v, 1, 16384)); }});
  c.options.push_back(
      {"--height", "", "H", "output height in pixels", "480 or the scene's",
       [&](const std::string& v) { f.height = uint32_t(parse_int("--height", v, 1, 16384)); }});
  c.options.push_back(
      {"--projection", "", "P", "perspective|fisheye (upward hemisphere, equidistant)",
       "perspective", [&](const std::string& v) {
         f.projection = cli::parse_choice("--projection", v, {"perspective", "fisheye"});
       }});
  c.options.push_back(
      {"--fov", "", "DEG", "vertical field of view of the perspective camera", "60 or the scene's",
       [&](const std::string& v) { f.fov_deg = parse_double("--fov", v, 1.0, 179.0); }});
  c.options.push_back({"--camera-altitude", "", "M", "camera height above the ground in metres",
                       "1.7 or the scene's", [&](const std::string& v) {
                         f.camera_altitude = parse_double("--camera-altitude", v, 0.0, 1e7);
                       }});
  c.options.push_back({"--sun-altitude", "", "DEG", "sun altitude above the horizon",
                       "30 or the scene's", [&](const std::string& v) {
                         f.sun_altitude_deg = parse_double("--sun-altitude", v, -90.0, 90.0);
                       }});
  c.options.push_back({"--sun-azimuth", "", "DEG", "sun azimuth from -Z toward +X",
                       "0 or the scene's", [&](const std::string& v) {
                         f.sun_azimuth_deg = parse_double("--sun-azimuth", v, -360.0, 360.0);
                       }});
  c.options.push_back(
      {"--exposure", "", "E", "exposure applied before the PNG tonemap", "8",
       [&](const std::string& v) { f.exposure = parse_double("--exposure", v, 0.0, 1e9); }});
  c.options.push_back({"--device", "", "N|NAME", "Vulkan device: index or part of its name",
                       "a GPU if there is one, else the first",
                       [&](const std::string& v) { f.device = v; }});
  c.options.push_back({"--validate", "", "",
                       "Khronos validation + synchronization validation; "
                       "any message makes the exit code 3",
                       "off (or env SHAFTS_VALIDATE=1)",
                       [&](const std::string&) { f.validate = true; }});
}

// The frame: the scene's (if any) with the command line's overrides on top.
FrameSpec make_spec(const FrameOptions& f, const std::vector<std::string>& positional) {
  FrameSpec s;
  if (!positional.empty()) {
    s = spec_from_scene(std::make_shared<const Scene>(load_scene(positional[0])));
  } else {
    s.camera.position = {0.0, 1.7, 0.0};
    s.camera.yfov = 60.0 * kDeg;
    s.sun_direction = sun_direction(30.0 * kDeg, 0.0);
  }
  if (f.width) s.width = *f.width;
  if (f.height) s.height = *f.height;
  s.projection = f.projection == "fisheye" ? Projection::Fisheye : Projection::Perspective;
  if (f.camera_altitude) s.camera.position.y = *f.camera_altitude;
  if (f.fov_deg) s.camera.yfov = *f.fov_deg * kDeg;
  if (f.sun_altitude_deg || f.sun_azimuth_deg) {
    SunAngles a = sun_angles(s.sun_direction);
    s.sun_direction = sun_direction(f.sun_altitude_deg ? *f.sun_altitude_deg * kDeg : a.altitude,
                                    f.sun_azimuth_deg ? *f.sun_azimuth_deg * kDeg : a.azimuth);
  }
  s.exposure = f.exposure;
  return s;
}

DeviceOptions device_options(const FrameOptions& f) {
  DeviceOptions d;
  d.validate = f.validate;
  d.selector = f.device;
  return d;
}

int finish(int code) {
  int messages = validation_message_count();
  if (messages > 0) {
    std::cerr << "shafts: " << messages << " validation message(s) reported\n";
    return code == 0 ? 3 : code;
  }
  return code;
}

int cmd_render(const std::vector<std::string>& args) {
  cli::Command c{"render",  "Render a frame to an EXR (linear radiance) and optionally a PNG.",
                 "[SCENE]", 1,
                 {},        {}};
  FrameOptions f;
  std::string out_exr, out_png;
  c.options.push_back({"--output", "-o", "OUT.exr", "EXR file to write (half-float RGBA, linear)",
                       "", [&](const std::string& v) { out_exr = v; }});
  c.options.push_back({"--png", "", "OUT.png", "also write a tonemapped 8-bit sRGB PNG", "",
                       [&](const std::string& v) { out_png = v; }});
  add_frame_options(c, f);
  if (!cli::parse(c, args)) return 0;
  if (out_exr.empty()) throw cli::UsageError("-o OUT.exr is required");
  FrameSpec spec = make_spec(f, c.positional);  // loads (and checks) the scene first
  Renderer r(device_options(f));
  RenderResult res = r.render(spec);
  write_exr(out_exr, res.hdr);
  if (!out_png.empty()) write_png_rgba8(out_png, res.ldr.width, res.ldr.height, res.ldr.rgba);
  return finish(0);
}

int cmd_graph(const std::vector<std::string>& args) {
  cli::Command c{"graph",   "Print the compiled render graph of the frame `render` would make.",
                 "[SCENE]", 1,
                 {},        {}};
  FrameOptions f;
  bool dot = false, steady = false;
  c.options.push_back({"--dot", "", "", "print Graphviz DOT instead of text", "",
                       [&](const std::string&) { dot = true; }});
  c.options.push_back({"--steady", "", "",
                       "print a later frame, which reuses the persistent tables", "",
                       [&](const std::string&) { steady = true; }});
  add_frame_options(c, f);
  if (!cli::parse(c, args)) return 0;
  FrameSpec spec = make_spec(f, c.positional);
  Renderer r(device_options(f));
  if (steady) r.render(spec);
  std::cout << r.graph_text(spec, dot);
  return finish(0);
}

int cmd_devices(const std::vector<std::string>& args) {
  cli::Command c{"devices", "List the Vulkan devices (index: name [type] API, driver).", "", 0, {},
                 {}};
  if (!cli::parse(c, args)) return 0;
  for (const std::string& d : list_devices()) std::cout << d << "\n";
  return 0;
}

const char* kUsage =
    "usage: shafts <command> [options]\n"
    "A Vulkan renderer for shafts of light (Moro, Miyazaki, Dobashi, Nishita 2006).\n\n"
    "commands:\n"
    "  render [SCENE] -o OUT.exr   render a frame (the embedded default sky without SCENE)\n"
    "  graph [SCENE]               print the frame's compiled render graph\n"
    "  devices                     list Vulkan devices\n"
    "  bench [SCENE...]            time frames: per-pass GPU times, median (min-max)\n"
    "  batch SCENES... -o OUTDIR   render scenes and manifest variants; skips up-to-date images\n\n"
    "  shafts <command> --help     options of a command\n"
    "  shafts --version            print the version\n";

}  // namespace
}  // namespace shafts

int main(int argc, char** argv) {
  using namespace shafts;
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "-h" || command == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (command == "--version") {
      std::cout << "shafts " << SHAFTS_VERSION << "\n";
      return 0;
    }
    if (command == "render") return cmd_render(args);
    if (command == "graph") return cmd_graph(args);
    if (command == "devices") return cmd_devices(args);
    if (command == "bench") return finish(run_bench(args));
    if (command == "batch") return finish(run_batch(args));
    std::cerr << "shafts: unknown command '" << command << "' (see shafts --help)\n";
    return 2;
  } catch (const cli::UsageError& e) {
    std::cerr << "shafts " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    std::cerr << "shafts " << command << ": " << msg << "\n";
    return finish(1);
  }
}
