// `shafts bench`: reproduces the paper's fps-against-slice-count table and
// reports error against run time for the paper's method (subtract, fp16 and
// fp32 accumulation), its baseline (Dobashi 2002: slices through the whole
// view volume) and the per-pixel ray march at several step counts, all against
// a converged ray march. Per-pass GPU times (timestamp queries) and wall-clock
// frame times are medians with min and max over the counted frames; methods are
// rendered interleaved (frame i of every method before frame i + 1), so a
// ratio between methods is measured under the same machine load. It measures;
// it never fails on speed.
#include "bench/bench.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include "bench/floors.h"
#include "engine/app/cli.h"
#include "engine/app/settings.h"
#include "engine/app/source_tree.h"
#include "engine/core/host.h"
#include "engine/frame/frame.h"
#include "engine/frame/frame_settings.h"
#include "engine/frame/renderer.h"
#include "engine/scene/scene_limits.h"
#include "engine/scene/volume.h"
#include "git_commit.h"

namespace shafts {
namespace {

struct Stats {
  double median = 0, min = 0, max = 0;
  size_t n = 0;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}

std::string fmt(const Stats& s, int digits = 1) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << s.median << " (" << s.min << "–" << s.max << ")";
  return o.str();
}

nlohmann::json to_json(const Stats& s) {
  return {{"median", s.median}, {"min", s.min}, {"max", s.max}, {"n", s.n}};
}

std::string device_description(const Device& d) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 p{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vkGetPhysicalDeviceProperties2(d.physical, &p);
  return std::string(p.properties.deviceName) + ", " + driver.driverName + " " + driver.driverInfo;
}

// One configuration of a scene: a method with its slice (or step) count.
struct Config {
  ShaftMethod method = ShaftMethod::None;
  uint32_t n = 0;         // slices, ray-march steps for raymarch, grid depth for froxel,
                          // samples along a line for epipolar
  uint32_t cloud_n = 0;   // cloud slices; 0 = the scene's own count
  uint32_t shadow_n = 0;  // shadow-map size; 0 = the default
  double scale = 1.0;     // the subtract methods' slice resolution (FrameSpec::shaft_scale)
  bool cull = true;       // the subtract methods' cull mask (FrameSpec::shaft_cull)
  // Where subtract and subtract32 sample their slabs (FrameSpec::slice_offsets).
  SliceOffsets offsets = SliceOffsets::Midpoint;
  // Whether epipolar sampling's marches use the min/max trees (FrameSpec::epipolar_trees).
  bool trees = false;
  // One swept format override (`--image-format-sweep`), "NAME=FORMAT"; empty:
  // the declared format (and those of --image-format).
  std::string format_override;
  // "subtract n=83 clouds=20 scale=0.5": the method and its count, then the
  // label word of each swept setting (SettingSweep::label) and the format.
  std::string label() const {
    std::string out = std::string(shaft_method_name(method)) +
                      (method == ShaftMethod::None ? "" : " n=" + std::to_string(n));
    for (const auto& [setting, value] : swept())
      if (std::string word = find_setting(setting)->sweep.label(value); !word.empty())
        out += " " + word;
    return out + (format_override.empty() ? "" : " " + format_override);
  }
  // The swept settings' values as `render` takes them ("": the sweep was not
  // given), in the order the label lists them.
  std::vector<std::pair<const char*, std::string>> swept() const {
    return {{"cloud_slices", cloud_n ? std::to_string(cloud_n) : ""},
            {"shadow_map_size", shadow_n ? std::to_string(shadow_n) : ""},
            {"shaft_scale", scale_text()},
            {"shaft_cull", cull ? "on" : "off"},
            {"slice_offsets", slice_offsets_name(offsets)},
            {"epipolar_trees", trees ? "on" : "off"}};
  }
  std::string scale_text() const {
    std::ostringstream o;
    o << scale;
    return o.str();
  }
};

// "8,16,32": whole numbers in [min, max], at least one, none repeated unless
// allow_repeats (cli::parse_list).
std::vector<uint32_t> parse_counts(const std::string& option, const std::string& v, int min,
                                   int max, bool allow_repeats = false) {
  return cli::parse_list(
      option, v,
      [&](const std::string& item) { return uint32_t(cli::parse_int(option, item, min, max)); },
      allow_repeats);
}

// The sweep option of a registry setting (settings.h, SettingSweep): a comma
// list of its values, each checked as `render` checks it, none repeated.
cli::Option sweep_option(const char* setting,
                         std::function<void(const std::vector<std::string>&)> take) {
  const Setting& s = *find_setting(setting);
  const char* option = s.sweep.option;
  return {option,
          "",
          s.sweep.value_name,
          s.sweep.help,
          s.sweep.default_text,
          [&s, option, take](const std::string& v) {
            take(cli::parse_list(option, v, [&](const std::string& item) {
              return check_setting_value(s, option, item);
            }));
          }};
}

std::vector<uint32_t> counts(const std::vector<std::string>& values) {
  std::vector<uint32_t> out;
  for (const std::string& v : values) out.push_back(uint32_t(std::stoul(v)));
  return out;
}

std::vector<bool> on_offs(const std::vector<std::string>& values) {
  std::vector<bool> out;
  for (const std::string& v : values) out.push_back(v == "on");
  return out;
}

struct Errors {
  double rel_rmse = 0;         // over the image, linear radiance
  double rel_rmse_shafts = 0;  // over the pixels the shadows change by > 1%
  double max_abs = 0;
  double psnr = 0;  // after the tonemap, 8-bit
};

// Errors of `img` against the reference `ref`; `open` is the frame without
// shafts, which defines the shafts region.
Errors errors_of(const ImageRGBA32F& img, const ImageRGBA32F& ref, const ImageRGBA32F& open,
                 double exposure) {
  Errors e;
  double se = 0, sr = 0, se_s = 0, sr_s = 0, se8 = 0;
  size_t px = size_t(img.width) * img.height;
  for (size_t p = 0; p < px; ++p) {
    bool shaft = false;
    for (int c = 0; c < 3; ++c) {
      double r = ref.rgba[p * 4 + c], o = open.rgba[p * 4 + c];
      if (std::abs(o - r) > 0.01 * std::max(std::abs(r), 1e-12)) shaft = true;
    }
    auto t = tonemap_to_srgb8(img.rgba[p * 4], img.rgba[p * 4 + 1], img.rgba[p * 4 + 2],
                              float(exposure));
    auto tr = tonemap_to_srgb8(ref.rgba[p * 4], ref.rgba[p * 4 + 1], ref.rgba[p * 4 + 2],
                               float(exposure));
    for (int c = 0; c < 3; ++c) {
      double d = double(img.rgba[p * 4 + c]) - ref.rgba[p * 4 + c];
      double r = ref.rgba[p * 4 + c];
      se += d * d;
      sr += r * r;
      if (shaft) {
        se_s += d * d;
        sr_s += r * r;
      }
      e.max_abs = std::max(e.max_abs, std::abs(d));
      double d8 = double(t[c]) - tr[c];
      se8 += d8 * d8;
    }
  }
  e.rel_rmse = sr > 0 ? std::sqrt(se / sr) : 0;
  e.rel_rmse_shafts = sr_s > 0 ? std::sqrt(se_s / sr_s) : 0;
  double mse8 = se8 / double(3 * px);
  e.psnr = mse8 > 0 ? 10 * std::log10(255.0 * 255.0 / mse8) : 99.0;
  return e;
}

struct Measured {
  std::string scene;
  Config config;
  std::map<std::string, std::vector<double>> pass_ms;
  std::vector<double> gpu_ms, wall_ms;
  double coverage = 0, fill = 0;
  int64_t clamped = -1;
  double peak_mib = 0;
  // The peak with the other aliasing setting: the measured peak moved by
  // what the plan's packing saves (RenderResult::transient_bytes).
  double peak_other_mib = 0;
  bool aliasing = true;
  uint32_t cloud_slices = 0;  // as rendered; 0 without clouds
  Errors err;
  // At a reduced shaft scale: the errors against the same configuration at
  // full scale (its image taken as the reference).
  std::optional<Errors> err_vs_full;
  // Each graphics pass's counts, from one frame (the last warm-up frame; the
  // counted frames are timed without queries). Empty without the queries.
  std::map<std::string, PassCounters> counters;
};

// The counts of the shafts' slice passes (graphics passes whose names start
// with "shafts"), summed: fragments shaded and fragments that contribute
// (the slices discard a fragment whose shield is zero, so what the
// occlusion query counts is what changes the image). -1 where not counted.
struct SliceCounts {
  int64_t shaded = -1, contributing = -1;
  double fraction() const { return shaded > 0 ? double(contributing) / double(shaded) : -1; }
};
SliceCounts slice_counts(const Measured& x) {
  SliceCounts s;
  for (const auto& [pass, c] : x.counters) {
    if (pass.rfind("shafts", 0) != 0 || c.fragments_shaded < 0) continue;
    s.shaded = std::max<int64_t>(s.shaded, 0) + c.fragments_shaded;
    if (c.fragments_written >= 0)
      s.contributing = std::max<int64_t>(s.contributing, 0) + c.fragments_written;
  }
  return s;
}
int64_t terrain_fragments(const Measured& x) {
  auto it = x.counters.find("terrain");
  return it == x.counters.end() ? -1 : it->second.fragments_shaded;
}
// "1.23 M" for a count, "-" where not counted.
std::string count_text(int64_t n) {
  if (n < 0) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(n >= 100000 ? 3 : 0)
    << (n >= 100000 ? double(n) * 1e-6 : double(n)) << (n >= 100000 ? " M" : "");
  return o.str();
}
std::string fraction_text(double f) {
  if (f < 0) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << 100 * f << "%";
  return o.str();
}

// Per counted frame, the summed GPU ms of the passes whose names start with
// `prefix` ("shafts": every shafts pass, the ray march's shafts_raymarch too;
// "cloud": the cloud passes).
std::vector<double> frame_ms_of_passes(const Measured& x, const std::string& prefix) {
  std::vector<double> sum;
  for (const auto& [pass, v] : x.pass_ms)
    if (pass.rfind(prefix, 0) == 0)
      for (size_t i = 0; i < v.size(); ++i) {
        if (sum.size() <= i) sum.resize(i + 1, 0);
        sum[i] += v[i];
      }
  return sum;
}

// The scene's frame at w x h; with volume_dims, its cloud volume resampled to
// those dims (an experiment on what volume size costs in time and memory).
FrameSpec scene_spec(const std::string& path, uint32_t w, uint32_t h,
                     std::optional<glm::uvec3> volume_dims) {
  Scene scene = load_scene(path);
  if (volume_dims && scene.clouds) scene.clouds = resample_volume(*scene.clouds, *volume_dims);
  FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(std::move(scene)));
  spec.width = w;
  spec.height = h;
  spec.sun_disc = false;  // the errors are the shafts' (FrameSpec::sun_disc)
  return spec;
}

}  // namespace

int run_bench(const std::vector<std::string>& args) {
  cli::Command c{
      "bench",      "Reproduce the paper's fps-against-slices table and error against run time.",
      "[SCENE...]", 16,
      {},           {}};
  bool quick = false, only = false;
  std::string out_dir, device;
  uint32_t width = 640, height = 480;
  int frames = 20, warmup = 2;
  uint32_t reference_steps = 1024;
  c.options.push_back({"--quick", "", "",
                       "valley (plus scenes given), n = 16 and 54, 160x120, 3 frames (CI)", "",
                       [&](const std::string&) { quick = true; }});
  c.options.push_back({"--only", "", "", "only the scenes given, not valley and cumulus too", "",
                       [&](const std::string&) { only = true; }});
  c.options.push_back({"--out", "", "DIR",
                       "write results.{md,csv,json} (and error_vs_time.png) there",
                       "print the table only", [&](const std::string& v) { out_dir = v; }});
  c.options.push_back({"--width", "", "W", "frame width", "640", [&](const std::string& v) {
                         width = uint32_t(cli::parse_int("--width", v, 1, 16384));
                       }});
  c.options.push_back({"--height", "", "H", "frame height", "480", [&](const std::string& v) {
                         height = uint32_t(cli::parse_int("--height", v, 1, 16384));
                       }});
  c.options.push_back(
      {"--frames", "", "N", "counted frames per configuration (after warm-up)", "20",
       [&](const std::string& v) { frames = cli::parse_int("--frames", v, 1, 100000); }});
  c.options.push_back({"--reference-steps", "", "N", "steps of the converged ray-marched reference",
                       "1024", [&](const std::string& v) {
                         reference_steps =
                             uint32_t(cli::parse_int("--reference-steps", v, 16, 1 << 16));
                       }});
  c.options.push_back({"--device", "", "N|NAME", "Vulkan device", "a GPU if there is one",
                       [&](const std::string& v) { device = v; }});
  std::vector<uint32_t> slices = {8, 16, 32, 54, 83, 128, 256};
  std::vector<uint32_t> march_steps = {16, 32, 64, 128, 256};
  std::vector<uint32_t> cloud_slices;      // empty: each scene's own
  std::vector<uint32_t> shadow_map_sizes;  // empty: the default
  std::vector<double> shaft_scales = {1.0};
  std::vector<ShaftMethod> methods = {ShaftMethod::Subtract,   ShaftMethod::Subtract32,
                                      ShaftMethod::FullVolume, ShaftMethod::RayMarch,
                                      ShaftMethod::Froxel,     ShaftMethod::Epipolar};
  std::vector<uint32_t> froxel_depths = {16, 32, 64, 128};
  std::vector<uint32_t> epipolar_samples = {64, 128, 256, 512};
  std::optional<glm::uvec3> volume_dims;
  ShaftDensity density = ShaftDensity::Constant;
  bool slices_given = false, steps_given = false, froxel_depths_given = false;
  bool epipolar_samples_given = false;
  c.options.push_back(sweep_option("shaft_slices", [&](const std::vector<std::string>& v) {
    slices = counts(v);
    slices_given = true;
  }));
  c.options.push_back({"--steps", "", "N,N,...", "ray-march step counts (method raymarch)",
                       "16,32,64,128,256", [&](const std::string& v) {
                         march_steps = parse_counts("--steps", v, 1, 1 << 16);
                         steps_given = true;
                       }});
  c.options.push_back(sweep_option("froxel_depth", [&](const std::vector<std::string>& v) {
    froxel_depths = counts(v);
    froxel_depths_given = true;
  }));
  c.options.push_back(sweep_option("epipolar_samples", [&](const std::vector<std::string>& v) {
    epipolar_samples = counts(v);
    epipolar_samples_given = true;
  }));
  c.options.push_back({"--methods", "", "M,M,...",
                       "shaft methods: subtract, subtract32, fullvolume, raymarch, froxel, "
                       "epipolar, and "
                       "subtract_inplace (the paper's fp16 blending in place, a precision "
                       "study; not in the default set). The frame without shafts, none, is "
                       "always measured; `none` alone: only it",
                       "all six", [&](const std::string& v) {
                         methods.clear();
                         if (v == "none") return;  // the frame without shafts only
                         std::vector<std::string> choices = shaft_method_names();
                         std::erase(choices, shaft_method_name(ShaftMethod::None));
                         for (const std::string& name :
                              cli::parse_choice_list("--methods", v, choices))
                           methods.push_back(*parse_shaft_method(name));
                       }});
  c.options.push_back(sweep_option(
      "cloud_slices", [&](const std::vector<std::string>& v) { cloud_slices = counts(v); }));
  std::vector<std::pair<std::string, std::string>> image_formats;
  bool aliasing = true;
  c.options.push_back(
      {"--image-format", "", "NAME=FORMAT",
       "make the render graph's image NAME in FORMAT in every configuration (as `render "
       "--image-format`); repeatable",
       "", [&](const std::string& v) {
         image_formats.push_back(cli::parse_image_format("--image-format", v));
       }});
  std::vector<std::string> format_sweep;  // "NAME=FORMAT" each, "" first (as declared)
  c.options.push_back(
      {"--image-format-sweep", "", "NAME=FORMAT,FORMAT,...",
       "every configuration once as declared and once with image NAME in each FORMAT "
       "(as `render --image-format`), interleaved like the other sweeps",
       "", [&](const std::string& v) {
         const size_t eq = v.find('=');
         if (eq == std::string::npos || eq == 0)
           throw cli::UsageError("--image-format-sweep: '" + v + "' is not NAME=FORMAT,...");
         const std::string name = v.substr(0, eq);
         format_sweep = {""};
         auto format_of = [&](const std::string& format) {
           return cli::parse_image_format("--image-format-sweep", name + "=" + format).second;
         };
         for (const std::string& f :
              cli::parse_list("--image-format-sweep", v.substr(eq + 1), format_of))
           format_sweep.push_back(name + "=" + f);
       }});
  c.options.push_back(
      {"--aliasing", "", "on|off", "transient images whose lifetimes do not overlap share memory",
       "on", [&](const std::string& v) { aliasing = cli::parse_on_off("--aliasing", v); }});
  c.options.push_back({"--shaft-density", "", "constant|local",
                       "I_v of the slice methods: the paper's constant density or the real one "
                       "at each sample (as `render --shaft-density`)",
                       "constant", [&](const std::string& v) {
                         density = *parse_shaft_density(
                             cli::parse_choice("--shaft-density", v, shaft_density_names()));
                       }});
  c.options.push_back(sweep_option(
      "shadow_map_size", [&](const std::vector<std::string>& v) { shadow_map_sizes = counts(v); }));
  c.options.push_back(sweep_option("shaft_scale", [&](const std::vector<std::string>& v) {
    shaft_scales.clear();
    for (const std::string& x : v) shaft_scales.push_back(std::strtod(x.c_str(), nullptr));
  }));
  std::vector<bool> cull_settings = {true};
  c.options.push_back(sweep_option(
      "shaft_cull", [&](const std::vector<std::string>& v) { cull_settings = on_offs(v); }));
  // The paper's midpoints unless told: the bench reproduces the paper's method.
  std::vector<SliceOffsets> offsets_settings = {SliceOffsets::Midpoint};
  c.options.push_back(sweep_option("slice_offsets", [&](const std::vector<std::string>& v) {
    offsets_settings.clear();
    for (const std::string& name : v) offsets_settings.push_back(*parse_slice_offsets(name));
  }));
  // Off unless told, as in `render`: on lavapipe the trees cost what they save
  // (passes/epipolar.cpp); both measure that in one run.
  std::vector<bool> trees_settings = {false};
  c.options.push_back(sweep_option(
      "epipolar_trees", [&](const std::vector<std::string>& v) { trees_settings = on_offs(v); }));
  c.options.push_back({"--volume-dims", "", "N|X,Y,Z",
                       "resample each scene's cloud volume to these dims first (cost and "
                       "memory against volume size; adds no detail)",
                       "as stored", [&](const std::string& v) {
                         std::vector<uint32_t> d = parse_counts("--volume-dims", v, 1,
                                                                int(kMaxVolumeVoxelsPerAxis), true);
                         if (d.size() == 1) d = {d[0], d[0], d[0]};
                         if (d.size() != 3) throw cli::UsageError("--volume-dims: give N or X,Y,Z");
                         volume_dims = glm::uvec3(d[0], d[1], d[2]);
                       }});
  bool measure_floors_too = false;
  c.options.push_back(
      {"--floors", "", "",
       "first measure this device's floors with small dedicated passes at the bench's "
       "resolution (ns per fragment: constant RGBA16F fill, additive RGBA16F blend of 8 "
       "full-screen layers, one shadow-compare fetch, one 3D-texture fetch, depth-only fill; "
       "ns per triangle: small depth-only triangles less their fragments), then set each "
       "graphics pass against the floor of its counted work: a slice pass's fragments x "
       "(blend + volume fetch - fill), the shadow map's fragments x depth fill, any other "
       "graphics pass's fragments x fill, each + triangles x triangle (a lower bound: the "
       "shading beyond that is left out)",
       "", [&](const std::string&) { measure_floors_too = true; }});
  if (!cli::parse(c, args)) return 0;

  // The bench's scenes (valley and cumulus), plus any given (--only: just those given). The sample
  // scenes are looked up like bench/plot.py: from the working directory (the
  // repository root), else in the installed data or the source tree
  // (engine/app/source_tree.h).
  std::vector<std::string> scenes;
  auto add_scene = [&](const std::string& path) {
    std::error_code ec;
    auto canonical = std::filesystem::weakly_canonical(path, ec);
    for (const std::string& s : scenes)
      if (!ec && std::filesystem::weakly_canonical(s, ec) == canonical) return;
    scenes.push_back(path);
  };
  auto sample = [](const std::string& name) {
    const std::string p = "scenes/" + name;
    auto found = find_data_file(p);      // engine/app/source_tree.h
    return found ? found->string() : p;  // not found: load_scene says so, naming the file
  };
  if (!only)
    for (const char* name : quick ? std::vector<const char*>{"valley.gltf"}
                                  : std::vector<const char*>{"valley.gltf", "cumulus.gltf"})
      add_scene(sample(name));
  for (const std::string& p : c.positional) add_scene(p);
  if (scenes.empty()) throw cli::UsageError("--only needs at least one SCENE");
  if (quick) {
    frames = std::min(frames, 3);
    warmup = 1;
    width = std::min(width, 160u);
    height = std::min(height, 120u);
    if (!slices_given) slices = {16, 54};
    if (!steps_given) march_steps = {32};
    if (!froxel_depths_given) froxel_depths = {32};
    if (!epipolar_samples_given) epipolar_samples = {256};
    reference_steps = std::min(reference_steps, 256u);
  }

  const std::string started = [] {
    std::time_t now = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    return std::string(buf);
  }();
  DeviceOptions dopt;
  dopt.selector = device;
  Renderer r(dopt);
  std::optional<Floors> floors;
  if (measure_floors_too) {
    std::cerr << "bench: floors\n";
    floors = measure_floors(r.device(), width, height, warmup, frames);
  }
  std::vector<Measured> results;
  for (const std::string& scene : scenes) {
    FrameSpec base = scene_spec(scene, width, height, volume_dims);
    base.shaft_density = density;
    base.image_formats = image_formats;
    base.aliasing = aliasing;
    std::string name = std::filesystem::path(scene).stem().string();
    // The references, rendered once, untimed.
    FrameSpec ref_spec = base;
    ref_spec.shaft_method = ShaftMethod::RayMarch;
    ref_spec.shaft_reference_steps = reference_steps;
    ImageRGBA32F reference = r.render(ref_spec).hdr;
    FrameSpec open_spec = base;
    open_spec.shaft_method = ShaftMethod::None;
    ImageRGBA32F open = r.render(open_spec).hdr;

    std::vector<Config> configs = {{ShaftMethod::None, 0}};
    for (ShaftMethod m : methods)
      for (uint32_t n : m == ShaftMethod::RayMarch   ? march_steps
                        : m == ShaftMethod::Froxel   ? froxel_depths
                        : m == ShaftMethod::Epipolar ? epipolar_samples
                                                     : slices)
        configs.push_back({m, n});
    // Every configuration at each of `values` of one field (cloud slices,
    // shadow-map size), when the scene has what the field is about.
    auto at_each = [&](const std::vector<uint32_t>& values, uint32_t Config::*field, bool applies) {
      if (values.empty() || !applies) return;
      std::vector<Config> each;
      for (const Config& k : configs)
        for (uint32_t v : values) {
          each.push_back(k);
          each.back().*field = v;
        }
      configs = each;
    };
    at_each(cloud_slices, &Config::cloud_n, base.has_clouds());
    at_each(shadow_map_sizes, &Config::shadow_n, base.has_terrain());
    {  // the subtract methods at each --shaft-scale; the others at full resolution
      std::vector<Config> each;
      for (const Config& k : configs) {
        bool scales = k.method == ShaftMethod::Subtract || k.method == ShaftMethod::Subtract32;
        for (double sc : scales ? shaft_scales : std::vector<double>{1.0}) {
          each.push_back(k);
          each.back().scale = sc;
        }
      }
      configs = each;
    }
    if (!format_sweep.empty()) {  // each configuration whose frame has the image, at each format
      const std::string image = format_sweep.back().substr(0, format_sweep.back().find('='));
      std::vector<Config> each;
      for (const Config& k : configs) {
        FrameSpec probe = base;
        probe.shaft_method = k.method;
        if (k.method != ShaftMethod::RayMarch && k.n) probe.shaft_slices = k.n;
        bool has = false;
        const FrameGraph frame = build_frame(probe, {});
        for (const ImageNode& img : frame.graph.images())
          has = has || (img.desc.name == image && !img.imported);
        for (const std::string& f : has ? format_sweep : std::vector<std::string>{""}) {
          each.push_back(k);
          each.back().format_override = f;
        }
      }
      configs = each;
    }
    {  // the subtract methods at full scale with and without the cull mask, as asked
      std::vector<Config> each;
      for (const Config& k : configs) {
        bool culls = (k.method == ShaftMethod::Subtract || k.method == ShaftMethod::Subtract32 ||
                      k.method == ShaftMethod::SubtractInPlace) &&
                     k.scale == 1.0;
        for (bool on : culls ? cull_settings : std::vector<bool>{true}) {
          each.push_back(k);
          each.back().cull = on;
        }
      }
      configs = each;
    }
    {  // subtract and subtract32 at full scale at each slab-offset setting (a reduced
       // scale keeps the midpoints: passes/shafts.cpp says why)
      std::vector<Config> each;
      for (const Config& k : configs) {
        bool offsets = (k.method == ShaftMethod::Subtract || k.method == ShaftMethod::Subtract32) &&
                       k.scale == 1.0;
        for (SliceOffsets o :
             offsets ? offsets_settings : std::vector<SliceOffsets>{offsets_settings.front()}) {
          each.push_back(k);
          each.back().offsets = o;
        }
      }
      configs = each;
    }
    {  // epipolar sampling with and without the min/max trees
      std::vector<Config> each;
      for (const Config& k : configs)
        for (bool on : k.method == ShaftMethod::Epipolar
                           ? trees_settings
                           : std::vector<bool>{trees_settings.front()}) {
          each.push_back(k);
          each.back().trees = on;
        }
      configs = each;
    }
    std::vector<Measured> m(configs.size());
    std::vector<FrameSpec> specs(configs.size(), base);
    for (size_t k = 0; k < configs.size(); ++k) {
      m[k].scene = name;
      m[k].config = configs[k];
      m[k].cloud_slices =
          base.has_clouds() ? (configs[k].cloud_n ? configs[k].cloud_n : base.cloud_slices) : 0;
      specs[k].shaft_method = configs[k].method;
      if (configs[k].method == ShaftMethod::RayMarch)
        specs[k].shaft_reference_steps = configs[k].n;
      else if (configs[k].method == ShaftMethod::Froxel)
        specs[k].froxel_depth = configs[k].n;
      else if (configs[k].method == ShaftMethod::Epipolar)
        specs[k].epipolar_samples = configs[k].n;
      else if (configs[k].n)
        specs[k].shaft_slices = configs[k].n;
      if (configs[k].cloud_n) specs[k].cloud_slices = configs[k].cloud_n;
      if (configs[k].shadow_n) specs[k].shadow_map_size = configs[k].shadow_n;
      specs[k].shaft_scale = configs[k].scale;
      specs[k].shaft_cull = configs[k].cull;
      specs[k].slice_offsets = configs[k].offsets;
      specs[k].epipolar_trees = configs[k].trees;
      if (!configs[k].format_override.empty())
        specs[k].image_formats.push_back(
            cli::parse_image_format("--image-format-sweep", configs[k].format_override));
    }
    // The first counted frame of each subtract configuration, kept while a
    // reduced scale is measured: the reduced ones are compared with it.
    const bool reduced_too =
        std::any_of(shaft_scales.begin(), shaft_scales.end(), [](double x) { return x < 1.0; });
    std::vector<ImageRGBA32F> first(configs.size());
    // Interleaved: every configuration's frame i before any frame i + 1.
    for (int i = 0; i < warmup + frames; ++i) {
      for (size_t k = 0; k < configs.size(); ++k) {
        // The frame's own peak: prepare_images restarts the device's count
        // once the previous configuration's blocks are released.
        Device& d = r.device();
        // The last warm-up frame counts fragments; the timed frames run
        // without queries (RecordOptions::counters: while one is active
        // llvmpipe runs fragment shaders built to count).
        RecordOptions ro;
        ro.counters = i == std::max(warmup - 1, 0);
        RenderResult res = r.render(specs[k], ro);
        if (ro.counters)
          for (const PassTime& p : res.pass_ms)
            if (p.counters.counted()) m[k].counters[p.pass] = p.counters;
        m[k].peak_mib = std::max(m[k].peak_mib, double(d.memory_peak) / (1024.0 * 1024.0));
        const double saving =
            double(res.transient_bytes - res.aliased_transient_bytes) / (1024.0 * 1024.0);
        m[k].aliasing = res.aliasing;
        m[k].peak_other_mib = res.aliasing ? m[k].peak_mib + saving : m[k].peak_mib - saving;
        if (i == warmup) {
          m[k].err = errors_of(res.hdr, reference, open, base.exposure);
          if (reduced_too && (configs[k].method == ShaftMethod::Subtract ||
                              configs[k].method == ShaftMethod::Subtract32))
            first[k] = res.hdr;
          m[k].coverage = res.shaft_coverage;
          m[k].fill = res.shaft_fill;
          m[k].clamped = res.shaft_clamped_pixels;
        }
        if (i < warmup) continue;
        double total = 0;
        for (const PassTime& p : res.pass_ms) {
          m[k].pass_ms[p.pass].push_back(p.ms);
          total += p.ms;
        }
        m[k].gpu_ms.push_back(total);
        m[k].wall_ms.push_back(res.wall_ms);
      }
      std::cerr << "bench: " << name << " frame " << (i + 1) << "/" << (warmup + frames) << "\r"
                << std::flush;
    }
    std::cerr << "\n";
    for (size_t k = 0; k < configs.size(); ++k)
      for (size_t j = 0; j < configs.size(); ++j) {
        const Config &a = configs[k], &b = configs[j];
        if (a.scale < 1.0 && b.scale == 1.0 && b.cull && a.format_override == b.format_override &&
            a.offsets == b.offsets && a.method == b.method && a.n == b.n &&
            a.cloud_n == b.cloud_n && a.shadow_n == b.shadow_n && !first[k].rgba.empty() &&
            !first[j].rgba.empty())
          m[k].err_vs_full = errors_of(first[k], first[j], open, base.exposure);
      }
    results.insert(results.end(), m.begin(), m.end());
  }

  // ---- report --------------------------------------------------------------
  // The goals' configurations: full resolution, the cull mask, no format
  // override, and the slab offsets given (by default the first measured).
  auto find = [&](const std::string& scene, ShaftMethod method, uint32_t n,
                  std::optional<SliceOffsets> offsets = std::nullopt) -> const Measured* {
    const SliceOffsets o = offsets.value_or(offsets_settings.front());
    for (const Measured& x : results)
      if (x.scene == scene && x.config.method == method && x.config.n == n &&
          x.config.scale == 1.0 && x.config.cull && x.config.offsets == o &&
          x.config.format_override.empty())
        return &x;
    return nullptr;
  };
  auto ratio_stats = [](const Measured& a, const Measured& b) {
    std::vector<double> v;
    for (size_t i = 0; i < std::min(a.wall_ms.size(), b.wall_ms.size()); ++i)
      v.push_back(a.wall_ms[i] / b.wall_ms[i]);
    return stats_of(v);
  };
  const std::string host = host_description(host_info());  // the markdown's and the JSON's
  std::ostringstream md;
  md << "# shafts bench\n\n"
     << "- device: " << device_description(r.device()) << "\n"
     << "- host: " << host << "\n"
     << "- resolution: " << width << "x" << height << "\n"
     << "- frames: " << frames << " counted after " << warmup
     << " warm-up, configurations interleaved\n"
     << "- reference: ray march, " << reference_steps << " steps, fp32\n"
     << "- I_v of the slice methods: "
     << (density == ShaftDensity::Local ? "local density (--shaft-density local)"
                                        : "the paper's constant density")
     << "\n"
     << "- commit: " << SHAFTS_GIT_COMMIT << "\n"
     << "- date: " << started << " (UTC, when the run started)\n\n"
     << "Times: median (min–max) in ms over the counted frames; fps = 1000 / median wall time. "
        "Wall = "
        "record + submit + wait for the whole frame (sky, terrain, clouds, shafts, output). On "
        "lavapipe a "
        "compute pass's timestamps under-report it (its work lands in a later interval), so the "
        "ray march "
        "(a compute pass) is compared by wall time. Errors against the reference: relative RMSE of "
        "linear "
        "radiance over the image and over the shafts region (pixels whose radiance the shadows "
        "change by "
        "more than 1%), max absolute error, PSNR of the tonemapped 8-bit image.\n\n";
  md << "## Frames per second against slice count (the paper's table)\n\n"
     << "The paper (GeForce 6800 GT, its own resolution): full scene with clouds (83 cloud slices) "
        "0.3 fps; "
        "shafts only, Fig. 4(b) and 4(c) with different slice counts, 11.4 and 21.2 fps; Fig. 7 "
        "shows "
        "n = 83, 54, 32.\n\n";
  // Columns: the slice methods this run measured, in --methods order; the
  // ratio only with both subtract and fullvolume.
  std::vector<ShaftMethod> slice_methods;
  for (ShaftMethod mth : methods)
    if (mth != ShaftMethod::RayMarch && mth != ShaftMethod::Froxel && mth != ShaftMethod::Epipolar)
      slice_methods.push_back(mth);
  const bool ratio_column = std::count(methods.begin(), methods.end(), ShaftMethod::Subtract) &&
                            std::count(methods.begin(), methods.end(), ShaftMethod::FullVolume);
  if (slice_methods.empty())
    md << "(no slice method in this run: `--methods`)\n";
  else {
    md << "| scene | n |";
    for (ShaftMethod mth : slice_methods) md << " " << shaft_method_name(mth) << " fps |";
    if (ratio_column) md << " subtract / fullvolume time |";
    md << "\n|---|---|";
    for (size_t i = 0; i < slice_methods.size() + ratio_column; ++i) md << "---|";
    md << "\n";
  }
  for (const std::string& scene : slice_methods.empty() ? std::vector<std::string>{} : scenes) {
    std::string name = std::filesystem::path(scene).stem().string();
    for (uint32_t n : slices) {
      md << "| " << name << " | " << n << " |";
      for (ShaftMethod mth : slice_methods) {
        const Measured* x = find(name, mth, n);
        md << " "
           << (x ? fmt(Stats{1000 / stats_of(x->wall_ms).median, 1000 / stats_of(x->wall_ms).max,
                             1000 / stats_of(x->wall_ms).min, 0},
                       2)
                 : "-")
           << " |";
      }
      const Measured* a = find(name, ShaftMethod::Subtract, n);
      const Measured* b = find(name, ShaftMethod::FullVolume, n);
      if (ratio_column) md << " " << (a && b ? fmt(ratio_stats(*a, *b), 2) : "-") << " |";
      md << "\n";
    }
  }
  md << "\n## Error against run time\n\n"
     << "| scene | configuration | frame wall ms | shafts pass GPU ms | rel. RMSE | rel. RMSE "
        "(shafts) | max abs "
        "| PSNR dB | coverage | clamped px | peak MiB (other aliasing) | slice fragments shaded | "
        "contributing | fraction | terrain fragments "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json js;
  js["device"] = device_description(r.device());
  js["host"] = host;
  js["width"] = width;
  js["height"] = height;
  js["frames"] = frames;
  js["reference_steps"] = reference_steps;
  js["shaft_density"] = shaft_density_name(density);
  js["image_formats"] = image_formats;
  js["aliasing"] = aliasing;
  js["commit"] = SHAFTS_GIT_COMMIT;
  js["date"] = started;
  std::ostringstream csv;
  csv << "scene,method,n,cloud_slices,wall_median_ms,wall_min_ms,wall_max_ms,gpu_median_ms,shafts_"
         "pass_median_"
         "ms,rel_rmse,"
         "rel_rmse_shafts,max_abs,psnr_db,coverage,clamped_pixels,peak_device_mib,slice_fragments_"
         "shaded,slice_fragments_contributing,slice_contributing_fraction,terrain_fragments_"
         "shaded,shaft_scale\n";
  for (const Measured& x : results) {
    Stats w = stats_of(x.wall_ms), g = stats_of(x.gpu_ms);
    Stats sp = stats_of(frame_ms_of_passes(x, "shafts"));
    const SliceCounts sc = slice_counts(x);
    md << "| " << x.scene << " | " << x.config.label() << " | " << fmt(w) << " | "
       << (sp.n ? fmt(sp) : "-") << " | " << std::setprecision(3) << x.err.rel_rmse << " | "
       << x.err.rel_rmse_shafts << " | " << x.err.max_abs << " | " << std::fixed
       << std::setprecision(1) << x.err.psnr << std::defaultfloat << " | " << std::setprecision(3)
       << x.coverage << " | " << x.clamped << " | " << std::setprecision(4) << x.peak_mib << " ("
       << (x.aliasing ? "" : "aliased ") << x.peak_other_mib << (x.aliasing ? " unaliased" : "")
       << ") | " << count_text(sc.shaded) << " | " << count_text(sc.contributing) << " | "
       << fraction_text(sc.fraction()) << " | " << count_text(terrain_fragments(x)) << " |\n";
    csv << x.scene << ',' << shaft_method_name(x.config.method) << ',' << x.config.n << ','
        << x.cloud_slices << ',' << w.median << ',' << w.min << ',' << w.max << ',' << g.median
        << ',' << sp.median << ',' << x.err.rel_rmse << ',' << x.err.rel_rmse_shafts << ','
        << x.err.max_abs << ',' << x.err.psnr << ',' << x.coverage << ',' << x.clamped << ','
        << x.peak_mib << ',' << sc.shaded << ',' << sc.contributing << ',' << sc.fraction() << ','
        << terrain_fragments(x) << ',' << x.config.scale << "\n";
    nlohmann::json jc;
    jc["scene"] = x.scene;
    jc["method"] = shaft_method_name(x.config.method);
    jc["n"] = x.config.n;
    jc["cloud_slices"] = x.cloud_slices;
    jc["shadow_map_size"] = x.config.shadow_n;
    jc["shaft_scale"] = x.config.scale;
    jc["shaft_culling"] = x.config.cull;
    jc["slice_offsets"] = slice_offsets_name(x.config.offsets);
    jc["epipolar_trees"] = x.config.trees;
    jc["image_format_override"] = x.config.format_override;
    jc["wall_ms"] = to_json(w);
    jc["gpu_ms"] = to_json(g);
    for (const auto& [pass, v] : x.pass_ms) jc["passes"][pass] = to_json(stats_of(v));
    jc["errors"] = {{"rel_rmse", x.err.rel_rmse},
                    {"rel_rmse_shafts", x.err.rel_rmse_shafts},
                    {"max_abs", x.err.max_abs},
                    {"psnr_db", x.err.psnr}};
    if (x.err_vs_full)
      jc["errors_against_full_scale"] = {{"rel_rmse", x.err_vs_full->rel_rmse},
                                         {"rel_rmse_shafts", x.err_vs_full->rel_rmse_shafts},
                                         {"max_abs", x.err_vs_full->max_abs},
                                         {"psnr_db", x.err_vs_full->psnr}};
    jc["coverage"] = x.coverage;
    jc["slice_fill"] = x.fill;
    jc["clamped_pixels"] = x.clamped;
    jc["peak_device_mib"] = x.peak_mib;
    jc["aliasing"] = x.aliasing;
    jc[x.aliasing ? "peak_device_mib_without_aliasing" : "peak_device_mib_with_aliasing"] =
        x.peak_other_mib;
    // Counts: -1 where not counted (a device without the queries).
    for (const auto& [pass, k] : x.counters) {
      nlohmann::json& jp = jc["counters"][pass];
      jp = {{"triangles", k.triangles},
            {"triangles_clipped", k.triangles_clipped},
            {"fragments_shaded", k.fragments_shaded},
            {"fragments_contributing", k.fragments_written}};
      if (floors)
        if (auto fl = pass_floor(*floors, pass, k)) {
          jp["floor_ms"] = fl->ms;
          jp["floor_model"] = fl->model;
        }
    }
    jc["slice_fragments"] = {{"shaded", sc.shaded},
                             {"contributing", sc.contributing},
                             {"contributing_fraction", sc.fraction()}};
    jc["terrain_fragments_shaded"] = terrain_fragments(x);
    js["configurations"].push_back(jc);
  }

  // Reduced-resolution shafts against the same configuration at full scale.
  if (std::any_of(results.begin(), results.end(),
                  [](const Measured& x) { return x.err_vs_full.has_value(); })) {
    md << "\n## Reduced-resolution shafts against full resolution\n\nEach `scale=` "
          "configuration's image against the same configuration's at scale 1 (taken as the "
          "reference; the shafts region is where the full-scale shadows change the "
          "radiance by more than 1%).\n\n| scene | configuration | rel. RMSE | rel. RMSE (shafts) "
          "| max abs | PSNR dB |\n|---|---|---|---|---|---|\n";
    for (const Measured& x : results)
      if (x.err_vs_full)
        md << "| " << x.scene << " | " << x.config.label() << " | " << std::setprecision(3)
           << x.err_vs_full->rel_rmse << " | " << x.err_vs_full->rel_rmse_shafts << " | "
           << x.err_vs_full->max_abs << " | " << std::fixed << std::setprecision(1)
           << x.err_vs_full->psnr << std::defaultfloat << " |\n";
  }

  // Where the time goes: every pass of every configuration.
  {
    std::vector<std::string> passes;
    for (const Measured& x : results)
      for (const auto& [pass, v] : x.pass_ms)
        if (std::find(passes.begin(), passes.end(), pass) == passes.end()) passes.push_back(pass);
    md << "\n## Per-pass GPU ms\n\nMedian (min–max) of each pass's timestamps; `-` where a "
          "configuration has no such pass.\n\n| scene | configuration |";
    for (const std::string& p : passes) md << " " << p << " |";
    md << "\n|---|---|";
    for (size_t i = 0; i < passes.size(); ++i) md << "---|";
    md << "\n";
    for (const Measured& x : results) {
      md << "| " << x.scene << " | " << x.config.label() << " |";
      for (const std::string& p : passes) {
        auto it = x.pass_ms.find(p);
        md << " " << (it == x.pass_ms.end() ? "-" : fmt(stats_of(it->second))) << " |";
      }
      md << "\n";
    }
  }

  // The device's floors (--floors) and each graphics pass against its own.
  if (floors) {
    md << "\n## This device's floors\n\n"
       << "Small dedicated passes (`--floors`, glsl/floor_*) at " << floors->width << "x"
       << floors->height << ": GPU time per unit, median (min–max) over the counted frames.\n\n"
       << "| floor | what | units per frame | ns per unit |\n|---|---|---|---|\n";
    for (const FloorMeasure& f : floors->measures) {
      Stats st = stats_of(f.ns);
      md << "| " << f.name << " | " << f.what << " | " << count_text(f.units) << " " << f.unit
         << "s" << (f.counted ? " (" + f.counted_as + ")" : " (not counted: from the geometry)")
         << " | " << fmt(st, 3) << " |\n";
      js["floors"][f.name] = {{"what", f.what},
                              {"unit", f.unit},
                              {"units", f.units},
                              {"units_counted", f.counted},
                              {"counted_as", f.counted_as},
                              {"ns_per_unit", to_json(st)}};
    }
    if (auto tri = floors->median_ns("triangles"))
      md << "\nTriangles: " << std::setprecision(4) << 1e6 / *tri << " per ms.\n";
  }
  {
    bool any_counted = false;
    for (const Measured& x : results) any_counted |= !x.counters.empty();
    if (any_counted) {
      md << "\n## Graphics passes: counted work" << (floors ? " and floor" : "") << "\n\n"
         << "Counts from one frame (pipeline-statistics and precise occlusion queries; "
            "contributing: past the depth test and not discarded)"
         << (floors ? "; floor: the pass's counted work at this device's floors (`--floors`), "
                      "and the pass's median GPU ms against it"
                    : "; `--floors` adds each pass's floor")
         << ".\n\n| scene | configuration | pass | GPU ms | triangles | fragments shaded | "
            "contributing | fraction |"
         << (floors ? " floor ms | × floor | floor model |" : "")
         << "\n|---|---|---|---|---|---|---|---|" << (floors ? "---|---|---|" : "") << "\n";
      for (const Measured& x : results)
        for (const auto& [pass, k] : x.counters) {
          auto t = x.pass_ms.find(pass);
          Stats st = t == x.pass_ms.end() ? Stats{} : stats_of(t->second);
          md << "| " << x.scene << " | " << x.config.label() << " | " << pass << " | "
             << (st.n ? fmt(st) : "-") << " | " << count_text(k.triangles) << " | "
             << count_text(k.fragments_shaded) << " | " << count_text(k.fragments_written) << " | "
             << fraction_text(k.fragments_shaded > 0 && k.fragments_written >= 0
                                  ? double(k.fragments_written) / double(k.fragments_shaded)
                                  : -1)
             << " |";
          if (floors) {
            auto fl = pass_floor(*floors, pass, k);
            std::ostringstream o;
            if (fl && fl->ms > 0 && st.n)
              o << std::fixed << std::setprecision(2) << fl->ms << " | " << std::setprecision(1)
                << st.median / fl->ms << "× | " << fl->model;
            else
              o << "- | - | -";
            md << " " << o.str() << " |";
          }
          md << "\n";
        }
    }
  }

  // The cloud passes: their GPU time per cloud slice count, from the
  // configurations without shafts (the shafts do not change the cloud passes).
  bool any_clouds = false;
  for (const Measured& x : results) any_clouds |= x.cloud_slices > 0;
  if (any_clouds) {
    md << "\n## Cloud passes\n\n"
       << "GPU ms of the passes whose names start with `cloud` (attenuation, slices, composite), "
          "summed per frame; frame wall ms beside. The shafts-free frame of each scene.\n\n"
       << "| scene | cloud slices | cloud passes GPU ms | frame wall ms | peak MiB |\n"
       << "|---|---|---|---|---|\n";
    for (const Measured& x : results) {
      if (!x.cloud_slices || x.config.method != ShaftMethod::None) continue;
      md << "| " << x.scene << " | " << x.cloud_slices << " | "
         << fmt(stats_of(frame_ms_of_passes(x, "cloud"))) << " | " << fmt(stats_of(x.wall_ms))
         << " | " << std::setprecision(4) << x.peak_mib << " |\n";
    }
  }

  // ---- goals ---------------------------------------------------------------
  // The targets of "fast and right by default" on this machine (targets, not
  // tests: the bench never fails on them). Each says the measured value, met
  // or missed and by how much (the factor between value and target), or "not
  // measured in this run" when the run lacks the configuration, resolution or
  // reference the goal is defined with.
  md << "\n## Goals\n\n";
  nlohmann::json jgoals = nlohmann::json::array();
  const bool goal_size = width == 640 && height == 480;
  const std::string size_note = "the goals are at 640x480; this run is " + std::to_string(width) +
                                "x" + std::to_string(height);
  auto number = [](double v, int digits = 3) {  // 3 significant digits, never 1e+03
    std::ostringstream o;
    if (std::abs(v) >= 1000)
      o << std::fixed << std::setprecision(0) << v;
    else
      o << std::setprecision(digits) << v;
    return o.str();
  };
  auto ms_text = [](double v) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(v < 100 ? 1 : 0) << v;
    return o.str();
  };
  // One goal: value against target, higher or lower is better.
  auto goal = [&](const std::string& what, double got, double want, bool higher_is_better,
                  const std::string& unit) {
    bool met = higher_is_better ? got >= want : got <= want;
    double by = higher_is_better ? want / std::max(got, 1e-12) : got / std::max(want, 1e-12);
    // A target of zero (no clamped pixel) has no ratio: the miss is the difference.
    const bool by_difference = !met && want == 0;
    const nlohmann::json missed_by = met             ? nlohmann::json(1.0)
                                     : by_difference ? nlohmann::json()
                                                     : nlohmann::json(by);
    md << "- " << what << ": " << number(got) << unit << " (goal "
       << (higher_is_better ? "≥ " : "≤ ") << number(want) << unit << ") — "
       << (met             ? std::string("met")
           : by_difference ? "missed by " + number(got - want) + unit
                           : "missed by " + number(by) + "×")
       << "\n";
    jgoals.push_back({{"goal", what},
                      {"value", got},
                      {"target", want},
                      {"higher_is_better", higher_is_better},
                      {"met", met},
                      {"missed_by_factor", missed_by}});
  };
  auto not_measured = [&](const std::string& what, const std::string& why) {
    md << "- " << what << ": not measured in this run (" << why << ")\n";
    jgoals.push_back({{"goal", what}, {"measured", false}, {"why", why}});
  };
  const std::string density_note =
      density == ShaftDensity::Local ? "local density" : "the paper's constant density";
  // Where a run measures both slab offsets (--slice-offsets midpoint,interleaved)
  // the full-resolution goals are given for each: the paper's midpoints and
  // render's default, interleaved offsets with the blur.
  auto offsets_note = [&](SliceOffsets o) {
    if (offsets_settings.size() < 2) return std::string();
    return std::string(o == SliceOffsets::Midpoint ? ", the paper's midpoints"
                                                   : ", interleaved offsets, render's default");
  };
  // 1. valley, the paper's method at n = 54: fps and error.
  for (SliceOffsets o : offsets_settings) {
    const std::string what = "valley, subtract n = 54 (" + density_note + offsets_note(o) + ")";
    const Measured* v = find("valley", ShaftMethod::Subtract, 54, o);
    if (!goal_size)
      not_measured(what, size_note);
    else if (!v)
      not_measured(what, "needs valley with subtract at n = 54");
    else {
      goal(what + ", fps", 1000 / stats_of(v->wall_ms).median, 11.4, true, " fps");
      if (reference_steps != 1024)
        not_measured(what + ", shafts-region relative RMSE against the 1024-step reference",
                     "this run's reference has " + std::to_string(reference_steps) +
                         " steps; its error is " + number(v->err.rel_rmse_shafts));
      else
        goal(what + ", shafts-region relative RMSE", v->err.rel_rmse_shafts, 0.02, false, "");
    }
  }
  {
    const std::string what = "valley, subtract n = 54 (" + density_note + ")";
    // Beside it, the same at half resolution (--shaft-scale 0.5), against
    // the same goals: the goals themselves are at full resolution.
    const std::string half = what + " at --shaft-scale 0.5";
    const Measured* h = nullptr;
    for (const Measured& x : results)
      if (x.scene == "valley" && x.config.method == ShaftMethod::Subtract && x.config.n == 54 &&
          x.config.scale == 0.5)
        h = &x;
    if (!goal_size)
      not_measured(half, size_note);
    else if (!h)
      not_measured(half, "needs valley with subtract at n = 54 and --shaft-scale 0.5");
    else {
      goal(half + ", fps", 1000 / stats_of(h->wall_ms).median, 11.4, true, " fps");
      if (reference_steps != 1024)
        not_measured(half + ", shafts-region relative RMSE against the 1024-step reference",
                     "this run's reference has " + std::to_string(reference_steps) +
                         " steps; its error is " + number(h->err.rel_rmse_shafts));
      else
        goal(half + ", shafts-region relative RMSE", h->err.rel_rmse_shafts, 0.02, false, "");
    }
  }
  // 2. valley without shafts: the frame wall time of the shafts-free
  // configuration, whose counted frames repeat one camera and sun (steady).
  {
    const std::string what = "valley without shafts, steady frame wall ms";
    const Measured* v = find("valley", ShaftMethod::None, 0);
    if (!goal_size)
      not_measured(what, size_note);
    else if (!v)
      not_measured(what, "needs valley");
    else
      goal(what, stats_of(v->wall_ms).median, 40.0, false, " ms");
  }
  // 3. cumulus full frame, 83 cloud slices, subtract n = 83.
  for (SliceOffsets o : offsets_settings) {
    const std::string what = "cumulus full frame (83 cloud slices), subtract n = 83 (" +
                             density_note + offsets_note(o) + ")";
    const Measured* cu = nullptr;
    for (const Measured& x : results)
      if (x.scene == "cumulus" && x.config.method == ShaftMethod::Subtract && x.config.n == 83 &&
          x.cloud_slices == 83 && x.config.scale == 1.0 && x.config.cull && x.config.offsets == o &&
          x.config.format_override.empty())
        cu = &x;
    if (!goal_size)
      not_measured(what, size_note);
    else if (!cu)
      not_measured(what, "needs cumulus with subtract at n = 83 and 83 cloud slices");
    else {
      goal(what + ", fps", 1000 / stats_of(cu->wall_ms).median, 3.0, true, " fps");
      if (reference_steps != 1024)
        not_measured(what + ", shafts-region relative RMSE against the 1024-step reference",
                     "this run's reference has " + std::to_string(reference_steps) +
                         " steps; its error is " + number(cu->err.rel_rmse_shafts));
      else
        goal(what + ", shafts-region relative RMSE", cu->err.rel_rmse_shafts, 0.02, false, "");
      if (cu->clamped < 0)
        not_measured(what + ", clamped pixels", "no clamp count read back");
      else
        goal(what + ", clamped pixels", double(cu->clamped), 0.0, false, "");
    }
  }
  // 4. At equal shafts-region error, the paper's method (subtract) >= 3x
  // faster than the ray march. Each method's error-against-time front is its
  // configurations (median frame wall ms, shafts-region relative RMSE)
  // sorted by time, keeping a point only when its error is below that of
  // every faster point (the least error the method reaches by that time).
  // Along the ray march's front the time at an error e is interpolated
  // between the two front points whose errors bracket e, linearly in
  // (log error, log time), as these fronts are near straight lines on the
  // bench's log-log plot; there is no extrapolation, so an error outside the
  // ray march's measured range has no ray-march time. For each point of the
  // subtract front with a ray-march time at its error, speedup = ray-march
  // time / subtract time; the goal's value is the largest of them (the
  // paper's method at its best operating point), named with its n and error.
  // With --cloud-slices or --shadow-map-size, the fronts are at the first
  // value given. Both slab offsets (--slice-offsets) are points of the
  // subtract front: each is the paper's method, sampled at the slabs'
  // middles or at interleaved offsets, and the front keeps whichever is
  // more accurate by a given time. Whole fronts, not one slice count.
  // Wall time, not GPU time: lavapipe's timestamps under-report the ray
  // march's compute pass.
  for (const std::string& scene : scenes) {
    std::string name = std::filesystem::path(scene).stem().string();
    const std::string what =
        name + ", at equal shafts-region error, ray march time / subtract time";
    auto front = [&](ShaftMethod mth) {
      std::vector<std::pair<double, const Measured*>> pts;  // (time, configuration)
      for (const Measured& x : results)
        if (x.scene == name && x.config.method == mth && x.err.rel_rmse_shafts > 0 &&
            (x.config.cloud_n == 0 || x.config.cloud_n == cloud_slices.front()) &&
            (x.config.shadow_n == 0 || x.config.shadow_n == shadow_map_sizes.front()) &&
            x.config.scale == 1.0 && x.config.cull && x.config.format_override.empty())
          pts.push_back({stats_of(x.wall_ms).median, &x});
      std::sort(pts.begin(), pts.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      std::vector<std::pair<double, const Measured*>> kept;
      for (const auto& p : pts)
        if (kept.empty() || p.second->err.rel_rmse_shafts < kept.back().second->err.rel_rmse_shafts)
          kept.push_back(p);
      return kept;
    };
    const bool has_sub = std::count(methods.begin(), methods.end(), ShaftMethod::Subtract);
    const bool has_march = std::count(methods.begin(), methods.end(), ShaftMethod::RayMarch);
    if (!has_sub || !has_march) {
      not_measured(what, "needs both subtract and raymarch in --methods");
      continue;
    }
    auto sub = front(ShaftMethod::Subtract), march = front(ShaftMethod::RayMarch);
    if (sub.empty() || march.empty()) {
      not_measured(what, "no configuration with a non-zero shafts-region error");
      continue;
    }
    double best = -1, best_err = 0;
    const Measured* best_at = nullptr;
    for (const auto& [t_sub, x] : sub) {
      const double e = x->err.rel_rmse_shafts;
      for (size_t i = 0; i < march.size(); ++i) {
        const double e1 = march[i].second->err.rel_rmse_shafts, t1 = march[i].first;
        double t_march = -1;
        if (e == e1)
          t_march = t1;
        else if (i + 1 < march.size()) {
          const double e2 = march[i + 1].second->err.rel_rmse_shafts, t2 = march[i + 1].first;
          if (e1 > e && e > e2) {
            double a = std::log(e / e1) / std::log(e2 / e1);
            t_march = std::exp(std::log(t1) + a * (std::log(t2) - std::log(t1)));
          }
        }
        if (t_march > 0) {
          double speedup = t_march / t_sub;
          if (speedup > best) {
            best = speedup;
            best_err = e;
            best_at = x;
          }
          break;
        }
      }
    }
    if (!best_at) {
      std::ostringstream why;
      why << "the fronts do not overlap in error: subtract "
          << number(sub.back().second->err.rel_rmse_shafts) << "–"
          << number(sub.front().second->err.rel_rmse_shafts) << ", raymarch "
          << number(march.back().second->err.rel_rmse_shafts) << "–"
          << number(march.front().second->err.rel_rmse_shafts);
      // Without overlap a bound is still known, if each front goes on the
      // way it points: the ray march's fastest point is more accurate than
      // every subtract point, so at subtract's errors it would take at most
      // that time (or, the other way, at least its slowest time).
      const auto& [t_fast, fast] = march.front();
      const auto& [t_slow, slow] = march.back();
      if (fast->err.rel_rmse_shafts < sub.back().second->err.rel_rmse_shafts) {
        double bound = 0;
        for (const auto& [t_sub, x] : sub) bound = std::max(bound, t_fast / t_sub);
        why << "; the ray march's fastest (" << fast->config.label() << ", " << ms_text(t_fast)
            << " ms) is already more accurate than every subtract configuration, so at their "
               "errors the speedup is at most "
            << number(bound) << "×; fewer --steps would measure it";
      } else if (slow->err.rel_rmse_shafts > sub.front().second->err.rel_rmse_shafts) {
        double bound = 1e300;
        for (const auto& [t_sub, x] : sub) bound = std::min(bound, t_slow / t_sub);
        why << "; the ray march's slowest (" << slow->config.label() << ", " << ms_text(t_slow)
            << " ms) is less accurate than every subtract configuration, so the speedup is at "
               "least "
            << number(bound) << "×; more --steps would measure it";
      }
      not_measured(what, why.str());
    } else
      goal(what + " (best at " + best_at->config.label() + ", error " + number(best_err) + ")",
           best, 3.0, true, "×");
  }
  // Beside the goals: the paper's method against its baseline (Dobashi 2002)
  // at equal slice count.
  // The shafts step itself: its passes' GPU time, paired frame by frame (the
  // slice passes are graphics passes, whose timestamps lavapipe does report).
  for (uint32_t n : slices)
    if (const Measured* a = find("valley", ShaftMethod::Subtract, n))
      if (const Measured* b = find("valley", ShaftMethod::FullVolume, n)) {
        std::vector<double> ta = frame_ms_of_passes(*a, "shafts"),
                            tb = frame_ms_of_passes(*b, "shafts"), ratio;
        for (size_t i = 0; i < std::min(ta.size(), tb.size()); ++i)
          ratio.push_back(tb[i] / std::max(ta[i], 1e-9));
        goal("valley n = " + std::to_string(n) +
                 ", fullvolume / subtract GPU time of the shafts passes",
             stats_of(ratio).median, 2.0, true, "×");
      }
  js["goals"] = jgoals;

  std::cout << md.str();
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    auto put = [&](const std::string& file, const std::string& text) {
      write_file_atomically(
          std::filesystem::path(out_dir) / file,
          std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
          "bench");
    };
    put("results.md", md.str());
    put("results.csv", csv.str());
    put("results.json", js.dump(2) + "\n");
    // The plot, with Debian's python3-matplotlib when it is there.
    // bench/plot.py from the working directory (the repository root, like the
    // sample scenes), else from the installed data or the source tree.
    const std::string plot = find_data_file("bench/plot.py").value_or("bench/plot.py").string();
    // `python3` first; then Debian's own interpreter, which has python3-matplotlib
    // even where another python3 comes first on PATH.
    std::string tail =
        " '" + plot + "' '" + (std::filesystem::path(out_dir) / "results.json").string() + "' '" +
        (std::filesystem::path(out_dir) / "error_vs_time.png").string() + "' 2>/dev/null";
    if (std::system(("python3" + tail).c_str()) != 0 &&
        std::system(("/usr/bin/python3" + tail).c_str()) != 0)
      std::cerr
          << "bench: no plot (needs python3 with matplotlib: apt-get install python3-matplotlib)\n";
  }
  return 0;
}

}  // namespace shafts
