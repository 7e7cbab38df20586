// shafts: the command line. Subcommands: render, graph, devices, view.
// Exit codes (README): 0 success; 1 the work failed (bad input file, device
// error); 2 bad command line; 3 validation messages were reported.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <optional>

#include "bench/bench.h"
#include "engine/app/batch.h"
#include "engine/app/cli.h"
#include "engine/app/source_tree.h"
#include "engine/app/stability.h"
#include "engine/core/image_io.h"
#include "engine/core/text.h"
#include "engine/frame/frame_settings.h"
#include "engine/frame/renderer.h"
#include "engine/graph/graph.h"
#include "engine/vk/device.h"
#ifdef SHAFTS_HAVE_VIEWER
#include "engine/app/viewer.h"
#endif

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
  std::optional<glm::dvec3> camera_position, camera_forward, camera_up;
  std::optional<double> sun_altitude_deg, sun_azimuth_deg;
  double exposure = 8.0;
  std::string device;
  bool validate = false;
  std::optional<std::string> shaft_method;    // shafts (passes/shafts.h)
  std::optional<ShaftDensity> shaft_density;  // I_v's density (README)
  std::optional<uint32_t> shaft_slices;
  std::optional<double> shaft_scale;          // the slices' resolution (FrameSpec::shaft_scale)
  std::optional<SliceOffsets> slice_offsets;  // where they sample their slabs
  std::optional<uint32_t> froxel_depth;       // the froxel grid's cells along a ray
  std::optional<uint32_t> epipolar_samples;   // the epipolar method's samples along a line
  std::optional<bool> epipolar_trees;         // its marches classified by min/max trees
  std::optional<uint32_t> cloud_slices;       // clouds (passes/clouds.h)
  std::optional<double> cloud_ambient;
  std::optional<double> terrain_ambient;
  std::optional<uint32_t> shadow_map_size;  // the terrain's shadow map (passes/shadow_map.h)
  // What the viewer's pass toggles switch off (make_spec applies them, cmd_view
  // hands them to the viewer as its toggles' starting state).
  bool terrain = true, clouds = true, surface_shadows = true;
  bool shaft_cull = true;  // FrameSpec::shaft_cull
  // Render graph experiments (FrameSpec::image_formats, FrameSpec::aliasing).
  std::vector<std::pair<std::string, std::string>> image_formats;
  bool aliasing = true;
};

// "X,Y,Z" (what `shafts view` prints as its final view).
glm::dvec3 parse_vec3(const std::string& option, const std::string& v) {
  glm::dvec3 out;
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    size_t end = i < 2 ? v.find(',', start) : v.size();
    if (end == std::string::npos || (i == 2 && v.find(',', start) != std::string::npos))
      throw cli::UsageError(option + ": expected X,Y,Z, got '" + v + "'");
    out[i] = cli::parse_double(option, v.substr(start, end - start), -1e12, 1e12);
    start = end + 1;
  }
  return out;
}

// Unit length unless already (so printed unit vectors come back bit for bit).
glm::dvec3 unit_or_throw(const std::string& option, glm::dvec3 v) {
  double len = glm::length(v);
  if (!(len > 0)) throw cli::UsageError(option + ": the vector is zero");
  return std::abs(len - 1.0) < 1e-12 ? v : v / len;
}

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
  c.options.push_back(
      {"--camera-position", "", "X,Y,Z", "camera position in metres", "the scene's",
       [&](const std::string& v) { f.camera_position = parse_vec3("--camera-position", v); }});
  c.options.push_back(
      {"--camera-forward", "", "X,Y,Z", "view direction (normalised)", "the scene's",
       [&](const std::string& v) { f.camera_forward = parse_vec3("--camera-forward", v); }});
  c.options.push_back({"--camera-up", "", "X,Y,Z",
                       "camera up (made orthogonal to the view direction)", "the scene's",
                       [&](const std::string& v) { f.camera_up = parse_vec3("--camera-up", v); }});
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
  std::string methods;
  for (const std::string& m : shaft_method_names()) methods += (methods.empty() ? "" : "|") + m;
  c.options.push_back({"--method", "", "M", "shafts of light: " + methods,
                       "subtract or the scene's", [&](const std::string& v) {
                         f.shaft_method = cli::parse_choice("--method", v, shaft_method_names());
                       }});
  c.options.push_back({"--slices", "", "N", "sampling slices of the shafts (paper Fig. 7)",
                       "83 or the scene's", [&](const std::string& v) {
                         f.shaft_slices =
                             uint32_t(parse_int("--slices", v, kMinSlices, kMaxSliceSetting));
                       }});
  c.options.push_back(
      {"--shaft-density", "", "constant|local",
       "I_v of eq. 7 for the slice methods: the real density at each sample with g_view "
       "along the ray, from the camera's scattering volume (beyond the paper: removes the "
       "constant density's bias, measured in the README), or the paper's constant density",
       "local", [&](const std::string& v) {
         f.shaft_density =
             *parse_shaft_density(cli::parse_choice("--shaft-density", v, shaft_density_names()));
       }});
  c.options.push_back(
      {"--shaft-scale", "", "S",
       "render the shafts' slices at S times the output's width and height (0.5: a quarter "
       "of the fragments) and upsample them with depth awareness; methods subtract and "
       "subtract32 only",
       "1", [&](const std::string& v) {
         f.shaft_scale = parse_double("--shaft-scale", v, kMinShaftScale, 1.0);
       }});
  c.options.push_back(
      {"--slice-offsets", "", "interleaved|midpoint",
       "where methods subtract and subtract32 sample each slice's slab: each pixel at its own "
       "offset from a fixed 4 x 4 pattern, then a depth-aware blur of the shafts (no slice "
       "bands), or every pixel at the slab's middle (the paper's)",
       "interleaved", [&](const std::string& v) {
         f.slice_offsets =
             *parse_slice_offsets(cli::parse_choice("--slice-offsets", v, slice_offsets_names()));
       }});
  c.options.push_back({"--froxel-depth", "", "N",
                       "method froxel: cells of its frustum-aligned grid along each view ray",
                       std::to_string(FrameSpec{}.froxel_depth), [&](const std::string& v) {
                         f.froxel_depth =
                             uint32_t(parse_int("--froxel-depth", v, 1, int(kMaxFroxelDepth)));
                       }});
  c.options.push_back({"--epipolar-samples", "", "N",
                       "method epipolar: samples along each epipolar line (a few ray-marched, "
                       "the rest interpolated)",
                       std::to_string(FrameSpec{}.epipolar_samples), [&](const std::string& v) {
                         f.epipolar_samples = uint32_t(
                             parse_int("--epipolar-samples", v, 2, int(kMaxEpipolarSamples)));
                       }});
  c.options.push_back(
      {"--epipolar-trees", "", "on|off",
       "method epipolar: on, each march tests the shadow map only where 1D min/max trees of "
       "it along the line cannot tell lit from shadowed (the same image); off, at every step",
       "off",
       [&](const std::string& v) { f.epipolar_trees = cli::parse_on_off("--epipolar-trees", v); }});
  c.options.push_back({"--cloud-slices", "", "N", "sampling slices of the clouds (paper §4.2)",
                       "83 or the scene's", [&](const std::string& v) {
                         f.cloud_slices =
                             uint32_t(parse_int("--cloud-slices", v, kMinSlices, kMaxSliceSetting));
                       }});
  c.options.push_back({"--cloud-ambient", "", "A",
                       "the clouds' ambient term (paper §7), a fraction of the sunlight",
                       "1 or the scene's", [&](const std::string& v) {
                         f.cloud_ambient =
                             parse_double("--cloud-ambient", v, 0.0, kMaxCloudAmbient);
                       }});
  c.options.push_back(
      {"--terrain-ambient", "", "A", "the terrain's skylight, a fraction of the sun's irradiance",
       "0.12 or the scene's", [&](const std::string& v) {
         f.terrain_ambient = parse_double("--terrain-ambient", v, 0.0, kMaxTerrainAmbient);
       }});
  c.options.push_back({"--shadow-map-size", "", "N",
                       "the terrain's shadow map is N x N texels over the whole terrain", "2048",
                       [&](const std::string& v) {
                         f.shadow_map_size = uint32_t(parse_int("--shadow-map-size", v, 16, 16384));
                       }});
  c.options.push_back({"--no-terrain", "", "", "leave the scene's terrain (and its shadows) out",
                       "", [&](const std::string&) { f.terrain = false; }});
  c.options.push_back({"--no-clouds", "", "", "leave the scene's cloud volume out", "",
                       [&](const std::string&) { f.clouds = false; }});
  c.options.push_back({"--no-surface-shadows", "", "",
                       "light the terrain as if nothing shadowed it (shafts are kept)", "",
                       [&](const std::string&) { f.surface_shadows = false; }});
  c.options.push_back({"--no-shaft-culling", "", "",
                       "shade every fragment of the subtract methods' slices, lit ones too, "
                       "instead of only where shadow may be (the same image; for measuring "
                       "what the cull mask saves)",
                       "", [&](const std::string&) { f.shaft_cull = false; }});
  c.options.push_back(
      {"--image-format", "", "NAME=FORMAT",
       "make the render graph's image NAME (as `shafts graph` lists them) in FORMAT, e.g. "
       "shafts_shielded=R32G32B32A32_SFLOAT; repeatable; refused when a pass cannot use it",
       "", [&](const std::string& v) {
         f.image_formats.push_back(cli::parse_image_format("--image-format", v));
       }});
  c.options.push_back(
      {"--aliasing", "", "on|off", "transient images whose lifetimes do not overlap share memory",
       "on", [&](const std::string& v) { f.aliasing = cli::parse_on_off("--aliasing", v); }});
}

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

// The frame: the scene's (if any; none: the built-in sky) with the command
// line's overrides on top. With toggles false (the viewer), --no-terrain and
// --no-clouds are left to the caller.
FrameSpec make_spec(const FrameOptions& f, const std::optional<std::string>& scene_file,
                    bool toggles = true) {
  FrameSpec s;
  if (scene_file) {
    auto scene = std::make_shared<Scene>(load_scene(*scene_file));
    if (toggles && !f.terrain) scene->terrain.reset();
    if (toggles && !f.clouds) scene->clouds.reset();
    s = spec_from_scene(std::move(scene));
  } else {
    s.camera.position = {0.0, 1.7, 0.0};
    s.camera.yfov = 60.0 * kDeg;
    s.sun_direction = sun_direction(30.0 * kDeg, 0.0);
  }
  if (f.width) s.width = *f.width;
  if (f.height) s.height = *f.height;
  s.projection = f.projection == "fisheye" ? Projection::Fisheye : Projection::Perspective;
  if (f.camera_position) s.camera.position = *f.camera_position;
  if (f.camera_forward) s.camera.forward = unit_or_throw("--camera-forward", *f.camera_forward);
  if (f.camera_up) s.camera.up = unit_or_throw("--camera-up", *f.camera_up);
  if (f.camera_forward || f.camera_up) {
    glm::dvec3 u = s.camera.up, fw = s.camera.forward;
    if (std::abs(glm::dot(u, fw)) > 1e-12) {
      u -= glm::dot(u, fw) * fw;
      if (glm::length(u) < 1e-6) throw cli::UsageError("--camera-up: parallel to the view");
      s.camera.up = glm::normalize(u);
    }
  }
  if (f.camera_altitude) s.camera.position.y = *f.camera_altitude;
  if (f.fov_deg) s.camera.yfov = *f.fov_deg * kDeg;
  if (f.sun_altitude_deg || f.sun_azimuth_deg) {
    SunAngles a = sun_angles(s.sun_direction);
    s.sun_direction = sun_direction(f.sun_altitude_deg ? *f.sun_altitude_deg * kDeg : a.altitude,
                                    f.sun_azimuth_deg ? *f.sun_azimuth_deg * kDeg : a.azimuth);
  }
  s.exposure = f.exposure;
  if (f.shaft_method) s.shaft_method = *parse_shaft_method(*f.shaft_method);
  if (f.shaft_slices) s.shaft_slices = *f.shaft_slices;
  if (f.shaft_density) s.shaft_density = *f.shaft_density;
  if (f.shaft_scale) s.shaft_scale = *f.shaft_scale;
  if (f.slice_offsets) s.slice_offsets = *f.slice_offsets;
  if (f.froxel_depth) s.froxel_depth = *f.froxel_depth;
  if (f.epipolar_samples) s.epipolar_samples = *f.epipolar_samples;
  if (f.epipolar_trees) s.epipolar_trees = *f.epipolar_trees;
  if (f.cloud_slices) s.cloud_slices = *f.cloud_slices;
  if (f.cloud_ambient) s.cloud_ambient = *f.cloud_ambient;
  if (f.terrain_ambient) s.terrain_ambient = *f.terrain_ambient;
  if (f.shadow_map_size) s.shadow_map_size = *f.shadow_map_size;
  s.surface_shadows = f.surface_shadows;
  s.shaft_cull = f.shaft_cull;
  s.image_formats = f.image_formats;
  s.aliasing = f.aliasing;
  if (std::string p = shaft_scale_problem(s); !p.empty())
    throw cli::UsageError("--shaft-scale: " + p);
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

int cmd_render(const std::vector<std::string>& args) {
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
  FrameOptions f;
  std::string out_exr, out_png, dump_dir;
  c.options.push_back({"--output", "-o", "OUT.exr", "EXR file to write (half-float RGBA, linear)",
                       "", [&](const std::string& v) { out_exr = v; }});
  c.options.push_back({"--png", "", "OUT.png", "also write a tonemapped 8-bit sRGB PNG", "",
                       [&](const std::string& v) { out_png = v; }});
  c.options.push_back(
      {"--dump-intermediates", "", "DIR",
       "also write every image of the frame as EXR, named after the pass that wrote it", "",
       [&](const std::string& v) { dump_dir = v; }});
  add_frame_options(c, f);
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
  FrameSpec spec = make_spec(f, scene_argument(c.positional, "render"));
  std::vector<std::filesystem::path> outputs{out_exr};
  if (!out_png.empty()) outputs.push_back(out_png);
  for (const std::filesystem::path& out : outputs) check_output_path(out);
  Renderer r(device_options(f));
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
  return finish(0);
}

int cmd_graph(const std::vector<std::string>& args) {
  cli::Command c{"graph",   "Print the compiled render graph of the frame `render` would make.",
                 "[SCENE]", 1,
                 {},        {}};
  FrameOptions f;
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
  add_frame_options(c, f);
  if (!cli::parse(c, args)) return 0;
  FrameSpec spec = make_spec(f, scene_argument(c.positional, "graph"));
  Renderer r(device_options(f));
  if (steady) r.render(spec);
  std::cout << r.graph_text(spec, json  ? Renderer::GraphFormat::Json
                                  : dot ? Renderer::GraphFormat::Dot
                                        : Renderer::GraphFormat::Text);
  return finish(0);
}

int cmd_devices(const std::vector<std::string>& args) {
  cli::Command c{"devices", "List the Vulkan devices (index: name [type] API, driver).", "", 0, {},
                 {}};
  if (!cli::parse(c, args)) return 0;
  for (const std::string& d : list_devices()) std::cout << d << "\n";
  return 0;
}

#ifdef SHAFTS_HAVE_VIEWER
int cmd_view(const std::vector<std::string>& args) {
  cli::Command c{"view", "Open the interactive viewer (README.md, \"Viewer\").", "[SCENE]", 1, {},
                 {}};
  FrameOptions f;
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
  add_frame_options(c, f);
  if (!cli::parse(c, args)) return 0;
  if ((!v.screenshot.empty() || !v.capture_window.empty()) && v.frames == 0)
    throw cli::UsageError("--screenshot and --capture-window need --frames N");
  try {
    (void)parse_view_script(v.script);
  } catch (const std::invalid_argument& e) {
    throw cli::UsageError(e.what());
  }
  v.terrain = f.terrain;
  v.clouds = f.clouds;
  FrameSpec spec = make_spec(f, scene_argument(c.positional, "view"), false);
  return finish(run_viewer(std::move(spec), device_options(f), v));
}
#endif

const char* kUsage =
    "usage: shafts <command> [options]\n"
    "A Vulkan renderer for shafts of light (Moro, Miyazaki, Dobashi, Nishita 2006).\n\n"
    "commands:\n"
    "  render [SCENE] -o OUT.exr   render a frame (scenes/valley.gltf without SCENE)\n"
    "  graph [SCENE]               print the frame's compiled render graph\n"
#ifdef SHAFTS_HAVE_VIEWER  // listed only where it exists
    "  view [SCENE]                interactive viewer (GLFW window, Dear ImGui controls)\n"
#endif
    "  devices                     list Vulkan devices\n"
    "  bench [SCENE...]            fps against slices, error against run time, per method\n"
    "  stability                   the stiff and extreme cases, every method: the table\n"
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
#ifdef SHAFTS_HAVE_VIEWER
    if (command == "view") return cmd_view(args);
#endif
    if (command == "devices") return cmd_devices(args);
    if (command == "bench") return finish(run_bench(args));
    if (command == "stability") return finish(run_stability_command(args));
    if (command == "batch") return finish(run_batch(args));
    std::cerr << "shafts: unknown command '" << escape_controls(command)
              << "' (see shafts --help)\n";
    return 2;
  } catch (const cli::UsageError& e) {
    // One line, whatever bytes the arguments held.
    std::cerr << "shafts " << escape_controls(command) << ": " << escape_controls(e.what()) << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::string msg = e.what();
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    std::cerr << "shafts " << escape_controls(command) << ": " << escape_controls(msg) << "\n";
    return finish(1);
  }
}
