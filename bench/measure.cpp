#include "bench/measure.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "engine/scene/volume.h"

namespace shafts {
namespace {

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

// The scene's frame at the bench's size and shared settings; with
// volume_dims, its cloud volume resampled to those dims (an experiment on
// what volume size costs in time and memory).
FrameSpec scene_spec(const std::string& path, const BenchOptions& o) {
  Scene scene = load_scene(path);
  if (o.volume_dims && scene.clouds) scene.clouds = resample_volume(*scene.clouds, *o.volume_dims);
  FrameSpec spec = spec_from_scene(std::make_shared<const Scene>(std::move(scene)));
  spec.width = o.width;
  spec.height = o.height;
  spec.sun_disc = false;  // the errors are the shafts' (FrameSpec::sun_disc)
  spec.shaft_density = o.density;
  spec.image_formats = o.image_formats;
  spec.aliasing = o.aliasing;
  return spec;
}

// The images the errors are taken against, rendered once, untimed: the
// converged ray march and the frame without shafts (which defines the
// shafts region).
struct References {
  ImageRGBA32F reference, open;
  double exposure = 0;
};

References render_references(Renderer& r, const FrameSpec& base, uint32_t reference_steps) {
  References refs;
  refs.exposure = base.exposure;
  FrameSpec ref_spec = base;
  ref_spec.shaft_method = ShaftMethod::RayMarch;
  ref_spec.shaft_reference_steps = reference_steps;
  refs.reference = r.render(ref_spec).hdr;
  FrameSpec open_spec = base;
  open_spec.shaft_method = ShaftMethod::None;
  refs.open = r.render(open_spec).hdr;
  return refs;
}

// What every frame of a configuration adds: its memory peak and, from the
// counting frame, its passes' counters.
void take_memory_and_counters(Measured& m, const RenderResult& res, bool counting,
                              uint64_t device_peak) {
  if (counting)
    for (const PassTime& p : res.pass_ms)
      if (p.counters.counted()) m.counters[p.pass] = p.counters;
  m.peak_mib = std::max(m.peak_mib, double(device_peak) / (1024.0 * 1024.0));
  const double saving =
      double(res.transient_bytes - res.aliased_transient_bytes) / (1024.0 * 1024.0);
  m.aliasing = res.aliasing;
  m.peak_other_mib = res.aliasing ? m.peak_mib + saving : m.peak_mib - saving;
}

// What a counted frame adds: its passes' GPU times and its wall time.
void take_times(Measured& m, const RenderResult& res) {
  double total = 0;
  for (const PassTime& p : res.pass_ms) {
    m.pass_ms[p.pass].push_back(p.ms);
    total += p.ms;
  }
  // No pass times (a device without timestamps): no GPU time, rather than 0.
  if (!res.pass_ms.empty()) m.gpu_ms.push_back(total);
  m.wall_ms.push_back(res.wall_ms);
}

// Each reduced-scale configuration's first counted image against that of the
// same configuration at full scale with the cull mask.
void compare_reduced_with_full(std::vector<Measured>& m, const std::vector<ImageRGBA32F>& first,
                               const References& refs) {
  for (size_t k = 0; k < m.size(); ++k)
    for (size_t j = 0; j < m.size(); ++j) {
      const Config &a = m[k].config, &b = m[j].config;
      if (a.scale < 1.0 && b.scale == 1.0 && b.cull && a.format_override == b.format_override &&
          a.offsets == b.offsets && a.method == b.method && a.n == b.n && a.cloud_n == b.cloud_n &&
          a.shadow_n == b.shadow_n && !first[k].rgba.empty() && !first[j].rgba.empty())
        m[k].err_vs_full = errors_of(first[k], first[j], refs.open, refs.exposure);
    }
}

std::vector<Measured> measure_scene(Renderer& r, const BenchOptions& o, const std::string& scene) {
  const FrameSpec base = scene_spec(scene, o);
  const std::string name = scene_name(scene);
  const References refs = render_references(r, base, o.reference_steps);
  const std::vector<Config> configs = configurations(o.sweep, base);
  std::vector<Measured> m(configs.size());
  std::vector<FrameSpec> specs;
  for (size_t k = 0; k < configs.size(); ++k) {
    m[k].scene = name;
    m[k].config = configs[k];
    m[k].cloud_slices =
        base.has_clouds() ? (configs[k].cloud_n ? configs[k].cloud_n : base.cloud_slices) : 0;
    specs.push_back(config_spec(base, configs[k]));
  }
  // The first counted frame of each configuration with a reduced scale, kept
  // while a reduced scale is measured: the reduced ones are compared with it.
  const std::vector<double>& scales = o.sweep.shaft_scales;
  const bool reduced_too =
      std::any_of(scales.begin(), scales.end(), [](double x) { return x < 1.0; });
  std::vector<ImageRGBA32F> first(configs.size());
  // Interleaved: every configuration's frame i before any frame i + 1.
  for (int i = 0; i < o.warmup + o.frames; ++i) {
    for (size_t k = 0; k < configs.size(); ++k) {
      // The last warm-up frame counts fragments; the timed frames run
      // without queries (RecordOptions::counters: while one is active
      // llvmpipe runs fragment shaders built to count).
      RecordOptions ro;
      ro.counters = i == std::max(o.warmup - 1, 0);
      RenderResult res = r.render(specs[k], ro);
      // The frame's own peak: prepare_images restarts the device's count
      // once the previous configuration's blocks are released.
      take_memory_and_counters(m[k], res, ro.counters, r.device().memory_peak);
      if (i == o.warmup) {
        m[k].err = errors_of(res.hdr, refs.reference, refs.open, refs.exposure);
        if (reduced_too && shaft_method_traits(configs[k].method).reduced_scale) first[k] = res.hdr;
        m[k].coverage = res.shaft_coverage;
        m[k].fill = res.shaft_fill;
        m[k].clamped = res.shaft_clamped_pixels;
      }
      if (i >= o.warmup) take_times(m[k], res);
    }
    std::cerr << "bench: " << name << " frame " << (i + 1) << "/" << (o.warmup + o.frames) << "\r"
              << std::flush;
  }
  std::cerr << "\n";
  compare_reduced_with_full(m, first, refs);
  return m;
}

}  // namespace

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

std::string scene_name(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

std::vector<Measured> measure_scenes(Renderer& renderer, const BenchOptions& options) {
  std::vector<Measured> results;
  for (const std::string& scene : options.scenes) {
    std::vector<Measured> m = measure_scene(renderer, options, scene);
    results.insert(results.end(), m.begin(), m.end());
  }
  return results;
}

const Measured* find_measured(const std::vector<Measured>& results, const std::string& scene,
                              ShaftMethod method, uint32_t n, SliceOffsets offsets) {
  for (const Measured& x : results)
    if (x.scene == scene && x.config.method == method && x.config.n == n && x.config.scale == 1.0 &&
        x.config.cull && x.config.offsets == offsets && x.config.format_override.empty())
      return &x;
  return nullptr;
}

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

}  // namespace shafts
