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
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include "engine/app/cli.h"
#include "engine/app/source_tree.h"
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
  uint32_t n = 0;         // slices, or ray-march steps for raymarch
  uint32_t cloud_n = 0;   // cloud slices; 0 = the scene's own count
  uint32_t shadow_n = 0;  // shadow-map size; 0 = the default
  std::string label() const {
    return std::string(shaft_method_name(method)) +
           (method == ShaftMethod::None ? "" : " n=" + std::to_string(n)) +
           (cloud_n ? " clouds=" + std::to_string(cloud_n) : "") +
           (shadow_n ? " shadow=" + std::to_string(shadow_n) : "");
  }
};

// "8,16,32": whole numbers in [min, max], at least one.
// "a,b,,c" -> {"a", "b", "", "c"} (an empty item is kept: its parser names it).
std::vector<std::string> split_commas(const std::string& v) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= v.size()) {
    size_t end = v.find(',', start);
    if (end == std::string::npos) end = v.size();
    out.push_back(v.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

std::vector<uint32_t> parse_counts_any(const std::string& option, const std::string& v, int min,
                                       int max) {
  std::vector<uint32_t> out;
  for (const std::string& item : split_commas(v))
    out.push_back(uint32_t(cli::parse_int(option, item, min, max)));
  return out;
}

// The same, none repeated (a repeated count would be measured twice under one name).
std::vector<uint32_t> parse_counts(const std::string& option, const std::string& v, int min,
                                   int max) {
  std::vector<uint32_t> out = parse_counts_any(option, v, min, max);
  for (size_t i = 0; i < out.size(); ++i)
    if (std::find(out.begin(), out.begin() + i, out[i]) != out.begin() + i)
      throw cli::UsageError(option + ": " + std::to_string(out[i]) + " is given twice");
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
  uint32_t cloud_slices = 0;  // as rendered; 0 without clouds
  Errors err;
};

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
  std::vector<ShaftMethod> methods = {ShaftMethod::Subtract, ShaftMethod::Subtract32,
                                      ShaftMethod::FullVolume, ShaftMethod::RayMarch};
  std::optional<glm::uvec3> volume_dims;
  ShaftDensity density = ShaftDensity::Constant;
  bool slices_given = false, steps_given = false;
  c.options.push_back({"--slices", "", "N,N,...", "shaft slice counts", "8,16,32,54,83,128,256",
                       [&](const std::string& v) {
                         slices = parse_counts("--slices", v, 1, int(kMaxSlices));
                         slices_given = true;
                       }});
  c.options.push_back({"--steps", "", "N,N,...", "ray-march step counts (method raymarch)",
                       "16,32,64,128,256", [&](const std::string& v) {
                         march_steps = parse_counts("--steps", v, 1, 1 << 16);
                         steps_given = true;
                       }});
  c.options.push_back({"--methods", "", "M,M,...",
                       "shaft methods: subtract, subtract32, fullvolume, raymarch, and "
                       "subtract_inplace (the paper's fp16 blending in place, a precision "
                       "study; not in the default set). The frame without shafts, none, is "
                       "always measured; `none` alone: only it",
                       "all four", [&](const std::string& v) {
                         methods.clear();
                         if (v == "none") return;  // the frame without shafts only
                         std::vector<std::string> choices = shaft_method_names();
                         std::erase(choices, shaft_method_name(ShaftMethod::None));
                         for (const std::string& item : split_commas(v)) {
                           std::string name = cli::parse_choice("--methods", item, choices);
                           ShaftMethod m = *parse_shaft_method(name);
                           if (std::find(methods.begin(), methods.end(), m) == methods.end())
                             methods.push_back(m);
                         }
                       }});
  c.options.push_back(
      {"--cloud-slices", "", "N,N,...",
       "cloud slice counts: every configuration of a scene with clouds at each (adds the "
       "\"Cloud passes\" table)",
       "each scene's own (83 in cumulus)", [&](const std::string& v) {
         cloud_slices = parse_counts("--cloud-slices", v, 1, int(kMaxSlices));
       }});
  c.options.push_back({"--shaft-density", "", "constant|local",
                       "I_v of the slice methods: the paper's constant density or the real one "
                       "at each sample (as `render --shaft-density`)",
                       "constant", [&](const std::string& v) {
                         density = *parse_shaft_density(
                             cli::parse_choice("--shaft-density", v, shaft_density_names()));
                       }});
  c.options.push_back({"--shadow-map-size", "", "N,N,...",
                       "shadow-map sizes: every configuration of a scene with terrain at each "
                       "(the terrain passes' cost against shadow-map size)",
                       "2048", [&](const std::string& v) {
                         shadow_map_sizes = parse_counts("--shadow-map-size", v, 16, 16384);
                       }});
  c.options.push_back({"--volume-dims", "", "N|X,Y,Z",
                       "resample each scene's cloud volume to these dims first (cost and "
                       "memory against volume size; adds no detail)",
                       "as stored", [&](const std::string& v) {
                         std::vector<uint32_t> d =
                             parse_counts_any("--volume-dims", v, 1, int(kMaxVolumeVoxelsPerAxis));
                         if (d.size() == 1) d = {d[0], d[0], d[0]};
                         if (d.size() != 3) throw cli::UsageError("--volume-dims: give N or X,Y,Z");
                         volume_dims = glm::uvec3(d[0], d[1], d[2]);
                       }});
  if (!cli::parse(c, args)) return 0;

  // The scenes, plus any given (--only: just those given). The sample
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
  std::vector<Measured> results;
  for (const std::string& scene : scenes) {
    FrameSpec base = scene_spec(scene, width, height, volume_dims);
    base.shaft_density = density;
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
      for (uint32_t n : m == ShaftMethod::RayMarch ? march_steps : slices)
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
      else if (configs[k].n)
        specs[k].shaft_slices = configs[k].n;
      if (configs[k].cloud_n) specs[k].cloud_slices = configs[k].cloud_n;
      if (configs[k].shadow_n) specs[k].shadow_map_size = configs[k].shadow_n;
    }
    // Interleaved: every configuration's frame i before any frame i + 1.
    for (int i = 0; i < warmup + frames; ++i) {
      for (size_t k = 0; k < configs.size(); ++k) {
        Device& d = r.device();
        d.memory_peak = d.memory_current;
        RenderResult res = r.render(specs[k]);
        m[k].peak_mib = std::max(m[k].peak_mib, double(d.memory_peak) / (1024.0 * 1024.0));
        if (i == warmup) {
          m[k].err = errors_of(res.hdr, reference, open, base.exposure);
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
    results.insert(results.end(), m.begin(), m.end());
  }

  // ---- report --------------------------------------------------------------
  auto find = [&](const std::string& scene, ShaftMethod method, uint32_t n) -> const Measured* {
    for (const Measured& x : results)
      if (x.scene == scene && x.config.method == method && x.config.n == n) return &x;
    return nullptr;
  };
  auto ratio_stats = [](const Measured& a, const Measured& b) {
    std::vector<double> v;
    for (size_t i = 0; i < std::min(a.wall_ms.size(), b.wall_ms.size()); ++i)
      v.push_back(a.wall_ms[i] / b.wall_ms[i]);
    return stats_of(v);
  };
  std::ostringstream md;
  md << "# shafts bench\n\n"
     << "- device: " << device_description(r.device()) << "\n"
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
    if (mth != ShaftMethod::RayMarch) slice_methods.push_back(mth);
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
        "| PSNR dB | coverage | clamped px | peak MiB "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json js;
  js["device"] = device_description(r.device());
  js["width"] = width;
  js["height"] = height;
  js["frames"] = frames;
  js["reference_steps"] = reference_steps;
  js["shaft_density"] = shaft_density_name(density);
  js["commit"] = SHAFTS_GIT_COMMIT;
  js["date"] = started;
  std::ostringstream csv;
  csv << "scene,method,n,cloud_slices,wall_median_ms,wall_min_ms,wall_max_ms,gpu_median_ms,shafts_"
         "pass_median_"
         "ms,rel_rmse,"
         "rel_rmse_shafts,max_abs,psnr_db,coverage,clamped_pixels,peak_device_mib\n";
  for (const Measured& x : results) {
    Stats w = stats_of(x.wall_ms), g = stats_of(x.gpu_ms);
    Stats sp = stats_of(frame_ms_of_passes(x, "shafts"));
    md << "| " << x.scene << " | " << x.config.label() << " | " << fmt(w) << " | "
       << (sp.n ? fmt(sp) : "-") << " | " << std::setprecision(3) << x.err.rel_rmse << " | "
       << x.err.rel_rmse_shafts << " | " << x.err.max_abs << " | " << std::fixed
       << std::setprecision(1) << x.err.psnr << std::defaultfloat << " | " << std::setprecision(3)
       << x.coverage << " | " << x.clamped << " | " << std::setprecision(4) << x.peak_mib << " |\n";
    csv << x.scene << ',' << shaft_method_name(x.config.method) << ',' << x.config.n << ','
        << x.cloud_slices << ',' << w.median << ',' << w.min << ',' << w.max << ',' << g.median
        << ',' << sp.median << ',' << x.err.rel_rmse << ',' << x.err.rel_rmse_shafts << ','
        << x.err.max_abs << ',' << x.err.psnr << ',' << x.coverage << ',' << x.clamped << ','
        << x.peak_mib << "\n";
    nlohmann::json jc;
    jc["scene"] = x.scene;
    jc["method"] = shaft_method_name(x.config.method);
    jc["n"] = x.config.n;
    jc["cloud_slices"] = x.cloud_slices;
    jc["shadow_map_size"] = x.config.shadow_n;
    jc["wall_ms"] = to_json(w);
    jc["gpu_ms"] = to_json(g);
    for (const auto& [pass, v] : x.pass_ms) jc["passes"][pass] = to_json(stats_of(v));
    jc["errors"] = {{"rel_rmse", x.err.rel_rmse},
                    {"rel_rmse_shafts", x.err.rel_rmse_shafts},
                    {"max_abs", x.err.max_abs},
                    {"psnr_db", x.err.psnr}};
    jc["coverage"] = x.coverage;
    jc["slice_fill"] = x.fill;
    jc["clamped_pixels"] = x.clamped;
    jc["peak_device_mib"] = x.peak_mib;
    js["configurations"].push_back(jc);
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

  // The cloud passes (issue 4): their GPU time per cloud slice count, from the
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

  // Goals of issue 6 (targets, not tests): where missed, by how much.
  md << "\n## Goals on this machine\n\n";
  auto goal = [&](const std::string& what, double got, double want, bool higher_is_better) {
    bool met = higher_is_better ? got >= want : got <= want;
    std::ostringstream o;
    o << "- " << what << ": " << std::setprecision(3) << got << " (goal "
      << (higher_is_better ? "≥ " : "≤ ") << want << ") — "
      << (met ? "met"
              : "missed by " +
                    [&] {
                      std::ostringstream f;
                      f << std::setprecision(3)
                        << (higher_is_better ? want / std::max(got, 1e-12) : got / want) << "x";
                      return f.str();
                    }())
      << "\n";
    md << o.str();
  };
  if (const Measured* v = find("valley", ShaftMethod::Subtract, 54))
    goal("valley, subtract, n = 54, fps", 1000 / stats_of(v->wall_ms).median, 11.4, true);
  if (const Measured* cu = find("cumulus", ShaftMethod::Subtract, 83))
    goal("cumulus full frame (83 cloud slices), subtract n = 83, fps",
         1000 / stats_of(cu->wall_ms).median, 3.0, true);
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
             stats_of(ratio).median, 2.0, true);
      }
  // At equal error: the ray-march configuration with the error closest to subtract n = 83's.
  for (const std::string& scene : scenes) {
    std::string name = std::filesystem::path(scene).stem().string();
    const Measured* s = find(name, ShaftMethod::Subtract, 83);
    if (!s) continue;
    const Measured* best = nullptr;
    for (const Measured& x : results)
      if (x.scene == name && x.config.method == ShaftMethod::RayMarch &&
          x.err.rel_rmse_shafts <= s->err.rel_rmse_shafts)
        if (!best || stats_of(x.wall_ms).median < stats_of(best->wall_ms).median) best = &x;
    if (std::find(methods.begin(), methods.end(), ShaftMethod::RayMarch) == methods.end())
      md << "- " << name << ": raymarch at subtract n = 83's error: not measured (no raymarch in "
         << "`--methods`)\n";
    else if (best)
      goal(name + ": raymarch at subtract n = 83's error (" + best->config.label() +
               ") / subtract time",
           stats_of(best->wall_ms).median / stats_of(s->wall_ms).median, 10.0, true);
    else
      md << "- " << name << ": no ray-march step count tried reaches subtract n = 83's error ("
         << s->err.rel_rmse_shafts << ")\n";
  }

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
