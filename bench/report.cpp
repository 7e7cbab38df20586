#include "bench/report.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "engine/app/source_tree.h"
#include "git_commit.h"

namespace shafts {
namespace {

// "12.3 (11.9–13.0)": median (min–max).
std::string stats_text(const Stats& s, int digits = 1) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << s.median << " (" << s.min << "–" << s.max << ")";
  return o.str();
}

nlohmann::json to_json(const Stats& s) {
  return {{"median", s.median}, {"min", s.min}, {"max", s.max}, {"n", s.n}};
}

nlohmann::json to_json(const Errors& e) {
  return {{"rel_rmse", e.rel_rmse},
          {"rel_rmse_shafts", e.rel_rmse_shafts},
          {"max_abs", e.max_abs},
          {"psnr_db", e.psnr}};
}

// "1.23 M" for a count, "-" where not counted.
std::string count_text(int64_t n) {
  if (n < 0) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(n >= 100000 ? 3 : 0)
    << (n >= 100000 ? double(n) * 1e-6 : double(n)) << (n >= 100000 ? " M" : "");
  return o.str();
}

// A CSV field: the median, or empty where nothing was measured (no timestamps).
std::string median_or_empty(const Stats& s) {
  std::ostringstream o;
  if (s.n) o << s.median;
  return o.str();
}

std::string fraction_text(double f) {
  if (f < 0) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(1) << 100 * f << "%";
  return o.str();
}

bool has_method(const BenchRun& run, ShaftMethod m) {
  const std::vector<ShaftMethod>& methods = run.options.sweep.methods;
  return std::count(methods.begin(), methods.end(), m);
}

// Per counted frame, a's wall time over b's.
Stats ratio_stats(const Measured& a, const Measured& b) {
  std::vector<double> v;
  for (size_t i = 0; i < std::min(a.wall_ms.size(), b.wall_ms.size()); ++i)
    v.push_back(a.wall_ms[i] / b.wall_ms[i]);
  return stats_of(v);
}

void write_header(std::ostream& md, const BenchRun& run) {
  const BenchOptions& o = run.options;
  md << "# shafts bench\n\n"
     << "- device: " << run.device << "\n"
     << "- host: " << run.host << "\n"
     << "- resolution: " << o.width << "x" << o.height << "\n"
     << "- frames: " << o.frames << " counted after " << o.warmup
     << " warm-up, configurations interleaved\n"
     << "- reference: ray march, " << o.reference_steps << " steps, fp32\n"
     << "- I_v of the slice methods: "
     << (o.density == ShaftDensity::Local ? "local density (--shaft-density local)"
                                          : "the paper's constant density")
     << "\n"
     << "- commit: " << SHAFTS_GIT_COMMIT << "\n"
     << "- date: " << run.started << " (UTC, when the run started)\n\n"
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
}

// The paper's table: each slice method's fps at each slice count.
void write_fps_table(std::ostream& md, const BenchRun& run) {
  md << "## Frames per second against slice count (the paper's table)\n\n"
     << "The paper (GeForce 6800 GT, its own resolution): full scene with clouds (83 cloud slices) "
        "0.3 fps; "
        "shafts only, Fig. 4(b) and 4(c) with different slice counts, 11.4 and 21.2 fps; Fig. 7 "
        "shows "
        "n = 83, 54, 32.\n\n";
  // Columns: the slice methods this run measured, in --methods order; the
  // ratio only with both subtract and fullvolume.
  std::vector<ShaftMethod> slice_methods;
  for (ShaftMethod mth : run.options.sweep.methods)
    if (shaft_method_traits(mth).slices) slice_methods.push_back(mth);
  const bool ratio_column =
      has_method(run, ShaftMethod::Subtract) && has_method(run, ShaftMethod::FullVolume);
  if (slice_methods.empty()) {
    md << "(no slice method in this run: `--methods`)\n";
    return;
  }
  md << "| scene | n |";
  for (ShaftMethod mth : slice_methods) md << " " << shaft_method_name(mth) << " fps |";
  if (ratio_column) md << " subtract / fullvolume time |";
  md << "\n|---|---|";
  for (size_t i = 0; i < slice_methods.size() + ratio_column; ++i) md << "---|";
  md << "\n";
  const SliceOffsets offsets = run.options.sweep.offsets_settings.front();
  for (const std::string& scene : run.options.scenes) {
    const std::string name = scene_name(scene);
    for (uint32_t n : run.options.sweep.slices) {
      md << "| " << name << " | " << n << " |";
      for (ShaftMethod mth : slice_methods) {
        const Measured* x = find_measured(run.results, name, mth, n, offsets);
        md << " "
           << (x ? stats_text(
                       Stats{1000 / stats_of(x->wall_ms).median, 1000 / stats_of(x->wall_ms).max,
                             1000 / stats_of(x->wall_ms).min, 0},
                       2)
                 : "-")
           << " |";
      }
      const Measured* a = find_measured(run.results, name, ShaftMethod::Subtract, n, offsets);
      const Measured* b = find_measured(run.results, name, ShaftMethod::FullVolume, n, offsets);
      if (ratio_column) md << " " << (a && b ? stats_text(ratio_stats(*a, *b), 2) : "-") << " |";
      md << "\n";
    }
  }
}

void write_error_table(std::ostream& md, const BenchRun& run) {
  md << "\n## Error against run time\n\n"
     << "| scene | configuration | frame wall ms | shafts pass GPU ms | rel. RMSE | rel. RMSE "
        "(shafts) | max abs "
        "| PSNR dB | coverage | clamped px | peak MiB (other aliasing) | slice fragments shaded | "
        "contributing | fraction | terrain fragments "
        "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Measured& x : run.results) {
    Stats w = stats_of(x.wall_ms);
    Stats sp = stats_of(frame_ms_of_passes(x, "shafts"));
    const SliceCounts sc = slice_counts(x);
    md << "| " << x.scene << " | " << x.config.label() << " | " << stats_text(w) << " | "
       << (sp.n ? stats_text(sp) : "-") << " | " << std::setprecision(3) << x.err.rel_rmse << " | "
       << x.err.rel_rmse_shafts << " | " << x.err.max_abs << " | " << std::fixed
       << std::setprecision(1) << x.err.psnr << std::defaultfloat << " | " << std::setprecision(3)
       << x.coverage << " | " << x.clamped << " | " << std::setprecision(4) << x.peak_mib << " ("
       << (x.aliasing ? "" : "aliased ") << x.peak_other_mib << (x.aliasing ? " unaliased" : "")
       << ") | " << count_text(sc.shaded) << " | " << count_text(sc.contributing) << " | "
       << fraction_text(sc.fraction()) << " | " << count_text(terrain_fragments(x)) << " |\n";
  }
}

// Reduced-resolution shafts against the same configuration at full scale.
void write_reduced_table(std::ostream& md, const BenchRun& run) {
  if (std::none_of(run.results.begin(), run.results.end(),
                   [](const Measured& x) { return x.err_vs_full.has_value(); }))
    return;
  md << "\n## Reduced-resolution shafts against full resolution\n\nEach `scale=` "
        "configuration's image against the same configuration's at scale 1 (taken as the "
        "reference; the shafts region is where the full-scale shadows change the "
        "radiance by more than 1%).\n\n| scene | configuration | rel. RMSE | rel. RMSE (shafts) "
        "| max abs | PSNR dB |\n|---|---|---|---|---|---|\n";
  for (const Measured& x : run.results)
    if (x.err_vs_full)
      md << "| " << x.scene << " | " << x.config.label() << " | " << std::setprecision(3)
         << x.err_vs_full->rel_rmse << " | " << x.err_vs_full->rel_rmse_shafts << " | "
         << x.err_vs_full->max_abs << " | " << std::fixed << std::setprecision(1)
         << x.err_vs_full->psnr << std::defaultfloat << " |\n";
}

// Where the time goes: every pass of every configuration.
void write_pass_table(std::ostream& md, const BenchRun& run) {
  std::vector<std::string> passes;
  for (const Measured& x : run.results)
    for (const auto& [pass, v] : x.pass_ms)
      if (std::find(passes.begin(), passes.end(), pass) == passes.end()) passes.push_back(pass);
  md << "\n## Per-pass GPU ms\n\n";
  if (passes.empty()) {
    md << "(no GPU times: the device has no timestamps)\n";
    return;
  }
  md << "Median (min–max) of each pass's timestamps; `-` where a "
        "configuration has no such pass.\n\n| scene | configuration |";
  for (const std::string& p : passes) md << " " << p << " |";
  md << "\n|---|---|";
  for (size_t i = 0; i < passes.size(); ++i) md << "---|";
  md << "\n";
  for (const Measured& x : run.results) {
    md << "| " << x.scene << " | " << x.config.label() << " |";
    for (const std::string& p : passes) {
      auto it = x.pass_ms.find(p);
      md << " " << (it == x.pass_ms.end() ? "-" : stats_text(stats_of(it->second))) << " |";
    }
    md << "\n";
  }
}

// The device's floors (--floors).
void write_floors_table(std::ostream& md, const Floors& floors) {
  md << "\n## This device's floors\n\n"
     << "Small dedicated passes (`--floors`, glsl/floor_*) at " << floors.width << "x"
     << floors.height << ": GPU time per unit, median (min–max) over the counted frames.\n\n"
     << "| floor | what | units per frame | ns per unit |\n|---|---|---|---|\n";
  for (const FloorMeasure& f : floors.measures)
    md << "| " << f.name << " | " << f.what << " | " << count_text(f.units) << " " << f.unit << "s"
       << (f.counted ? " (" + f.counted_as + ")" : " (not counted: from the geometry)") << " | "
       << stats_text(stats_of(f.ns), 3) << " |\n";
  if (auto tri = floors.median_ns("triangles"))
    md << "\nTriangles: " << std::setprecision(4) << 1e6 / *tri << " per ms.\n";
}

// One graphics pass's counted work, and with --floors its floor.
void write_counted_pass(std::ostream& md, const BenchRun& run, const Measured& x,
                        const std::string& pass, const PassCounters& k) {
  auto t = x.pass_ms.find(pass);
  Stats st = t == x.pass_ms.end() ? Stats{} : stats_of(t->second);
  md << "| " << x.scene << " | " << x.config.label() << " | " << pass << " | "
     << (st.n ? stats_text(st) : "-") << " | " << count_text(k.triangles) << " | "
     << count_text(k.fragments_shaded) << " | " << count_text(k.fragments_written) << " | "
     << fraction_text(k.fragments_shaded > 0 && k.fragments_written >= 0
                          ? double(k.fragments_written) / double(k.fragments_shaded)
                          : -1)
     << " |";
  if (run.floors) {
    auto fl = pass_floor(*run.floors, pass, k);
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

// Each graphics pass's counted work where the device counts it.
void write_counted_work(std::ostream& md, const BenchRun& run) {
  bool any_counted = false;
  for (const Measured& x : run.results) any_counted |= !x.counters.empty();
  if (!any_counted) {
    md << "\n## Graphics passes: counted work\n\n(not counted: the device has no "
          "pipeline-statistics or precise occlusion queries, or no timestamps)\n";
    return;
  }
  const bool floors = run.floors.has_value();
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
  for (const Measured& x : run.results)
    for (const auto& [pass, k] : x.counters) write_counted_pass(md, run, x, pass, k);
}

// The cloud passes: their GPU time per cloud slice count, from the
// configurations without shafts (the shafts do not change the cloud passes).
void write_cloud_table(std::ostream& md, const BenchRun& run) {
  bool any_clouds = false;
  for (const Measured& x : run.results) any_clouds |= x.cloud_slices > 0;
  if (!any_clouds) return;
  md << "\n## Cloud passes\n\n"
     << "GPU ms of the passes whose names start with `cloud` (attenuation, slices, composite), "
        "summed per frame; frame wall ms beside. The shafts-free frame of each scene.\n\n"
     << "| scene | cloud slices | cloud passes GPU ms | frame wall ms | peak MiB |\n"
     << "|---|---|---|---|---|\n";
  for (const Measured& x : run.results) {
    if (!x.cloud_slices || x.config.method != ShaftMethod::None) continue;
    md << "| " << x.scene << " | " << x.cloud_slices << " | "
       << stats_text(stats_of(frame_ms_of_passes(x, "cloud"))) << " | "
       << stats_text(stats_of(x.wall_ms)) << " | " << std::setprecision(4) << x.peak_mib << " |\n";
  }
}

// One configuration's every measurement.
nlohmann::json config_json(const Measured& x, const std::optional<Floors>& floors) {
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
  jc["wall_ms"] = to_json(stats_of(x.wall_ms));
  // null where the device has no timestamps
  jc["gpu_ms"] = x.gpu_ms.empty() ? nlohmann::json() : to_json(stats_of(x.gpu_ms));
  for (const auto& [pass, v] : x.pass_ms) jc["passes"][pass] = to_json(stats_of(v));
  jc["errors"] = to_json(x.err);
  if (x.err_vs_full) jc["errors_against_full_scale"] = to_json(*x.err_vs_full);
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
  const SliceCounts sc = slice_counts(x);
  jc["slice_fragments"] = {{"shaded", sc.shaded},
                           {"contributing", sc.contributing},
                           {"contributing_fraction", sc.fraction()}};
  jc["terrain_fragments_shaded"] = terrain_fragments(x);
  return jc;
}

}  // namespace

std::string device_description(const Device& d) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 p{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vkGetPhysicalDeviceProperties2(d.physical, &p);
  std::string text =
      std::string(p.properties.deviceName) + ", " + driver.driverName + " " + driver.driverInfo;
  // What the run could not measure, in words, where the device lacks (or
  // SHAFTS_DEVICE_WITHOUT masks) a capability the measurements use.
  std::string absent;
  for (const CapabilityInfo& c : capability_table())
    if (!has_capability(d, c.capability))
      absent += std::string(absent.empty() ? "" : ", ") + c.name +
                (d.masked & capability_bit(c.capability) ? " (masked)" : "");
  if (!absent.empty()) text += "; without " + absent;
  if (!has_capability(d, Capability::Timestamps))
    text += ": no GPU times, floors or counts in this run";
  else if (!d.pipeline_statistics || !d.occlusion_precise)
    text += ": some fragment counts are not measured (-)";
  return text;
}

std::string markdown_report(const BenchRun& run) {
  std::ostringstream md;
  write_header(md, run);
  write_fps_table(md, run);
  write_error_table(md, run);
  write_reduced_table(md, run);
  write_pass_table(md, run);
  if (run.floors) write_floors_table(md, *run.floors);
  write_counted_work(md, run);
  write_cloud_table(md, run);
  return md.str();
}

std::string csv_report(const BenchRun& run) {
  std::ostringstream csv;
  csv << "scene,method,n,cloud_slices,wall_median_ms,wall_min_ms,wall_max_ms,gpu_median_ms,shafts_"
         "pass_median_"
         "ms,rel_rmse,"
         "rel_rmse_shafts,max_abs,psnr_db,coverage,clamped_pixels,peak_device_mib,slice_fragments_"
         "shaded,slice_fragments_contributing,slice_contributing_fraction,terrain_fragments_"
         "shaded,shaft_scale\n";
  for (const Measured& x : run.results) {
    Stats w = stats_of(x.wall_ms), g = stats_of(x.gpu_ms);
    Stats sp = stats_of(frame_ms_of_passes(x, "shafts"));
    const SliceCounts sc = slice_counts(x);
    csv << x.scene << ',' << shaft_method_name(x.config.method) << ',' << x.config.n << ','
        << x.cloud_slices << ',' << w.median << ',' << w.min << ',' << w.max << ','
        << median_or_empty(g) << ',' << median_or_empty(sp) << ',' << x.err.rel_rmse << ','
        << x.err.rel_rmse_shafts << ',' << x.err.max_abs << ',' << x.err.psnr << ',' << x.coverage
        << ',' << x.clamped << ',' << x.peak_mib << ',' << sc.shaded << ',' << sc.contributing
        << ',' << sc.fraction() << ',' << terrain_fragments(x) << ',' << x.config.scale << "\n";
  }
  return csv.str();
}

nlohmann::json json_report(const BenchRun& run) {
  const BenchOptions& o = run.options;
  nlohmann::json js;
  js["device"] = run.device;
  js["host"] = run.host;
  js["width"] = o.width;
  js["height"] = o.height;
  js["frames"] = o.frames;
  js["reference_steps"] = o.reference_steps;
  js["shaft_density"] = shaft_density_name(o.density);
  js["image_formats"] = o.image_formats;
  js["aliasing"] = o.aliasing;
  js["commit"] = SHAFTS_GIT_COMMIT;
  js["date"] = run.started;
  for (const Measured& x : run.results) js["configurations"].push_back(config_json(x, run.floors));
  if (run.floors)
    for (const FloorMeasure& f : run.floors->measures)
      js["floors"][f.name] = {{"what", f.what},
                              {"unit", f.unit},
                              {"units", f.units},
                              {"units_counted", f.counted},
                              {"counted_as", f.counted_as},
                              {"ns_per_unit", to_json(stats_of(f.ns))}};
  return js;
}

void write_reports(const std::string& out_dir, const std::string& md, const std::string& csv,
                   const nlohmann::json& json) {
  std::filesystem::create_directories(out_dir);
  auto put = [&](const std::string& file, const std::string& text) {
    write_file_atomically(
        std::filesystem::path(out_dir) / file,
        std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
        "bench");
  };
  put("results.md", md);
  put("results.csv", csv);
  put("results.json", json.dump(2) + "\n");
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

}  // namespace shafts
