#include "bench/options.h"

#include <algorithm>
#include <filesystem>
#include <functional>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "engine/app/cli.h"
#include "engine/app/settings.h"
#include "engine/app/source_tree.h"
#include "engine/frame/frame_settings.h"
#include "engine/scene/scene_limits.h"

namespace shafts {
namespace {

// The methods measured without --methods: every method but the precision
// study (subtract_inplace) and none (always measured).
const char* const kDefaultMethods[] = {"subtract", "subtract32", "fullvolume",
                                       "raymarch", "froxel",     "epipolar"};

// Which options were given, where --quick changes the defaults of the others.
struct GivenOptions {
  bool quick = false, only = false;
  bool slices = false, steps = false, froxel_depths = false, epipolar_samples = false;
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

Sweep default_sweep() {
  Sweep s;
  for (const char* name : kDefaultMethods) s.methods.push_back(*parse_shaft_method(name));
  s.slices = {8, 16, 32, 54, 83, 128, 256};
  s.march_steps = {16, 32, 64, 128, 256};
  s.froxel_depths = {16, 32, 64, 128};
  s.epipolar_samples = {64, 128, 256, 512};
  s.shaft_scales = {1.0};
  s.cull_settings = {true};
  // The paper's midpoints unless told: the bench reproduces the paper's method.
  s.offsets_settings = {SliceOffsets::Midpoint};
  // Off unless told, as in `render`: on lavapipe the trees cost what they save
  // (passes/epipolar.cpp); both measure that in one run.
  s.trees_settings = {false};
  return s;
}

// What is run and where it goes: the scenes, size, frame counts, device.
void add_run_options(cli::Command& c, BenchOptions& o, GivenOptions& given) {
  c.options.push_back({"--quick", "", "",
                       "valley (plus scenes given), n = 16 and 54, 160x120, 3 frames (CI)", "",
                       [&](const std::string&) { given.quick = true; }});
  c.options.push_back({"--only", "", "", "only the scenes given, not valley and cumulus too", "",
                       [&](const std::string&) { given.only = true; }});
  c.options.push_back({"--out", "", "DIR",
                       "write results.{md,csv,json} (and error_vs_time.png) there",
                       "print the table only", [&](const std::string& v) { o.out_dir = v; }});
  c.options.push_back({"--width", "", "W", "frame width", "640", [&](const std::string& v) {
                         o.width = uint32_t(cli::parse_int("--width", v, 1, 16384));
                       }});
  c.options.push_back({"--height", "", "H", "frame height", "480", [&](const std::string& v) {
                         o.height = uint32_t(cli::parse_int("--height", v, 1, 16384));
                       }});
  c.options.push_back(
      {"--frames", "", "N", "counted frames per configuration (after warm-up)", "20",
       [&](const std::string& v) { o.frames = cli::parse_int("--frames", v, 1, 100000); }});
  c.options.push_back({"--reference-steps", "", "N", "steps of the converged ray-marched reference",
                       "1024", [&](const std::string& v) {
                         o.reference_steps =
                             uint32_t(cli::parse_int("--reference-steps", v, 16, 1 << 16));
                       }});
  c.options.push_back({"--device", "", "N|NAME", "Vulkan device", "a GPU if there is one",
                       [&](const std::string& v) { o.device = v; }});
  c.options.push_back({"--device-without", "", "NAME,...",
                       "treat these optional device capabilities as absent, to measure their "
                       "fallbacks (as render --device-without)",
                       "none (or env SHAFTS_DEVICE_WITHOUT=NAME,...)", [&](const std::string& v) {
                         try {
                           o.device_without |= parse_capability_mask(v, "--device-without");
                         } catch (const std::invalid_argument& e) {
                           throw cli::UsageError(e.what());
                         }
                       }});
}

// The methods and the counts each is measured at, and the cloud slices.
void add_count_options(cli::Command& c, Sweep& s, GivenOptions& given) {
  c.options.push_back(sweep_option("shaft_slices", [&](const std::vector<std::string>& v) {
    s.slices = counts(v);
    given.slices = true;
  }));
  c.options.push_back({"--steps", "", "N,N,...", "ray-march step counts (method raymarch)",
                       "16,32,64,128,256", [&](const std::string& v) {
                         s.march_steps = parse_counts("--steps", v, 1, 1 << 16);
                         given.steps = true;
                       }});
  c.options.push_back(sweep_option("froxel_depth", [&](const std::vector<std::string>& v) {
    s.froxel_depths = counts(v);
    given.froxel_depths = true;
  }));
  c.options.push_back(sweep_option("epipolar_samples", [&](const std::vector<std::string>& v) {
    s.epipolar_samples = counts(v);
    given.epipolar_samples = true;
  }));
  c.options.push_back({"--methods", "", "M,M,...",
                       "shaft methods: subtract, subtract32, fullvolume, raymarch, froxel, "
                       "epipolar, and "
                       "subtract_inplace (the paper's fp16 blending in place, a precision "
                       "study; not in the default set). The frame without shafts, none, is "
                       "always measured; `none` alone: only it",
                       "all six", [&](const std::string& v) {
                         s.methods.clear();
                         if (v == "none") return;  // the frame without shafts only
                         std::vector<std::string> choices = shaft_method_names();
                         std::erase(choices, shaft_method_name(ShaftMethod::None));
                         for (const std::string& name :
                              cli::parse_choice_list("--methods", v, choices))
                           s.methods.push_back(*parse_shaft_method(name));
                       }});
  c.options.push_back(sweep_option(
      "cloud_slices", [&](const std::vector<std::string>& v) { s.cloud_slices = counts(v); }));
}

// The image formats and the frame settings every configuration shares or the sweep varies.
void add_frame_options(cli::Command& c, BenchOptions& o) {
  Sweep& s = o.sweep;
  c.options.push_back(
      {"--image-format", "", "NAME=FORMAT",
       "make the render graph's image NAME in FORMAT in every configuration (as `render "
       "--image-format`); repeatable",
       "", [&](const std::string& v) {
         o.image_formats.push_back(cli::parse_image_format("--image-format", v));
       }});
  c.options.push_back(
      {"--image-format-sweep", "", "NAME=FORMAT,FORMAT,...",
       "every configuration once as declared and once with image NAME in each FORMAT "
       "(as `render --image-format`), interleaved like the other sweeps",
       "", [&](const std::string& v) {
         const size_t eq = v.find('=');
         if (eq == std::string::npos || eq == 0)
           throw cli::UsageError("--image-format-sweep: '" + v + "' is not NAME=FORMAT,...");
         const std::string name = v.substr(0, eq);
         s.format_sweep = {""};
         auto format_of = [&](const std::string& format) {
           return cli::parse_image_format("--image-format-sweep", name + "=" + format).second;
         };
         for (const std::string& f :
              cli::parse_list("--image-format-sweep", v.substr(eq + 1), format_of))
           s.format_sweep.push_back(name + "=" + f);
       }});
  c.options.push_back(
      {"--aliasing", "", "on|off", "transient images whose lifetimes do not overlap share memory",
       "on", [&](const std::string& v) { o.aliasing = cli::parse_on_off("--aliasing", v); }});
  c.options.push_back({"--shaft-density", "", "constant|local",
                       "I_v of the slice methods: the paper's constant density or the real one "
                       "at each sample (as `render --shaft-density`)",
                       "constant", [&](const std::string& v) {
                         o.density = *parse_shaft_density(
                             cli::parse_choice("--shaft-density", v, shaft_density_names()));
                       }});
  c.options.push_back(sweep_option("shadow_map_size", [&](const std::vector<std::string>& v) {
    s.shadow_map_sizes = counts(v);
  }));
  c.options.push_back(sweep_option("shaft_scale", [&](const std::vector<std::string>& v) {
    s.shaft_scales.clear();
    for (const std::string& x : v) s.shaft_scales.push_back(std::strtod(x.c_str(), nullptr));
  }));
  c.options.push_back(sweep_option(
      "shaft_cull", [&](const std::vector<std::string>& v) { s.cull_settings = on_offs(v); }));
  c.options.push_back(sweep_option("slice_offsets", [&](const std::vector<std::string>& v) {
    s.offsets_settings.clear();
    for (const std::string& name : v) s.offsets_settings.push_back(*parse_slice_offsets(name));
  }));
  c.options.push_back(sweep_option(
      "epipolar_trees", [&](const std::vector<std::string>& v) { s.trees_settings = on_offs(v); }));
}

// Experiments beside the sweep: the volume's size and the device's floors.
void add_experiment_options(cli::Command& c, BenchOptions& o) {
  c.options.push_back({"--volume-dims", "", "N|X,Y,Z",
                       "resample each scene's cloud volume to these dims first (cost and "
                       "memory against volume size; adds no detail)",
                       "as stored", [&](const std::string& v) {
                         std::vector<uint32_t> d = parse_counts("--volume-dims", v, 1,
                                                                int(kMaxVolumeVoxelsPerAxis), true);
                         if (d.size() == 1) d = {d[0], d[0], d[0]};
                         if (d.size() != 3) throw cli::UsageError("--volume-dims: give N or X,Y,Z");
                         o.volume_dims = glm::uvec3(d[0], d[1], d[2]);
                       }});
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
       "", [&](const std::string&) { o.measure_floors = true; }});
}

// The bench's scenes (valley and cumulus), plus any given (--only: just those
// given), each once. The sample scenes are looked up like bench/plot.py: from
// the working directory (the repository root), else in the installed data or
// the source tree (engine/app/source_tree.h).
std::vector<std::string> bench_scenes(const std::vector<std::string>& given_scenes,
                                      const GivenOptions& given) {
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
  if (!given.only)
    for (const char* name : given.quick ? std::vector<const char*>{"valley.gltf"}
                                        : std::vector<const char*>{"valley.gltf", "cumulus.gltf"})
      add_scene(sample(name));
  for (const std::string& p : given_scenes) add_scene(p);
  if (scenes.empty()) throw cli::UsageError("--only needs at least one SCENE");
  return scenes;
}

// --quick: small and short (CI), the counts not given cut to one or two.
void apply_quick(BenchOptions& o, const GivenOptions& given) {
  o.frames = std::min(o.frames, 3);
  o.warmup = 1;
  o.width = std::min(o.width, 160u);
  o.height = std::min(o.height, 120u);
  if (!given.slices) o.sweep.slices = {16, 54};
  if (!given.steps) o.sweep.march_steps = {32};
  if (!given.froxel_depths) o.sweep.froxel_depths = {32};
  if (!given.epipolar_samples) o.sweep.epipolar_samples = {256};
  o.reference_steps = std::min(o.reference_steps, 256u);
}

}  // namespace

std::optional<BenchOptions> parse_bench_options(const std::vector<std::string>& args) {
  cli::Command c{
      "bench",      "Reproduce the paper's fps-against-slices table and error against run time.",
      "[SCENE...]", 16,
      {},           {}};
  BenchOptions o;
  o.sweep = default_sweep();
  GivenOptions given;
  add_run_options(c, o, given);
  add_count_options(c, o.sweep, given);
  add_frame_options(c, o);
  add_experiment_options(c, o);
  c.see_also = "bench/README.md";
  if (!cli::parse(c, args)) return std::nullopt;
  o.scenes = bench_scenes(c.positional, given);
  if (given.quick) apply_quick(o, given);
  return o;
}

}  // namespace shafts
