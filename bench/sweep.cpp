#include "bench/sweep.h"

#include <sstream>

#include "engine/app/cli.h"
#include "engine/app/settings.h"

namespace shafts {
namespace {

// A sweep's values for the configurations one configuration becomes: each of
// `values` where the sweep applies to it, else just `otherwise`.
template <typename T, typename Applies, typename Set>
std::vector<Config> each_of(const std::vector<Config>& configs, const std::vector<T>& values,
                            const T& otherwise, Applies applies, Set set) {
  std::vector<Config> each;
  for (const Config& k : configs)
    for (const T& v : applies(k) ? values : std::vector<T>{otherwise}) {
      each.push_back(k);
      set(each.back(), v);
    }
  return each;
}

// Whether the frame of `config` (its method and count on `base`) has the
// graph image `image` as one of its own (not imported): the format sweep
// only multiplies the configurations it can apply to.
bool frame_has_image(const FrameSpec& base, const Config& config, const std::string& image) {
  FrameSpec probe = base;
  probe.shaft_method = config.method;
  if (uint32_t* count = shaft_count(probe, config.method); count && config.n) *count = config.n;
  const FrameGraph frame = build_frame(probe, {});
  for (const ImageNode& img : frame.graph.images())
    if (img.desc.name == image && !img.imported) return true;
  return false;
}

}  // namespace

std::string Config::label() const {
  std::string out = std::string(shaft_method_name(method)) +
                    (method == ShaftMethod::None ? "" : " n=" + std::to_string(n));
  for (const auto& [setting, value] : swept())
    if (std::string word = find_setting(setting)->sweep.label(value); !word.empty())
      out += " " + word;
  return out + (format_override.empty() ? "" : " " + format_override);
}

std::vector<std::pair<const char*, std::string>> Config::swept() const {
  std::ostringstream scale_text;
  scale_text << scale;
  return {{"cloud_slices", cloud_n ? std::to_string(cloud_n) : ""},
          {"shadow_map_size", shadow_n ? std::to_string(shadow_n) : ""},
          {"shaft_scale", scale_text.str()},
          {"shaft_cull", cull ? "on" : "off"},
          {"slice_offsets", slice_offsets_name(offsets)},
          {"epipolar_trees", trees ? "on" : "off"}};
}

const std::vector<uint32_t>& Sweep::counts_of(ShaftMethod m) const {
  switch (shaft_method_traits(m).count) {
    case ShaftCount::MarchSteps:
      return march_steps;
    case ShaftCount::GridDepth:
      return froxel_depths;
    case ShaftCount::LineSamples:
      return epipolar_samples;
    case ShaftCount::Slices:
    case ShaftCount::None:
      break;
  }
  return slices;
}

std::vector<Config> configurations(const Sweep& sweep, const FrameSpec& base) {
  std::vector<Config> configs = {{ShaftMethod::None, 0}};
  for (ShaftMethod m : sweep.methods)
    for (uint32_t n : sweep.counts_of(m)) configs.push_back({m, n});
  auto always = [](const Config&) { return true; };
  // Cloud slices and shadow-map sizes where the scene has clouds or terrain
  // and the sweep was given.
  if (!sweep.cloud_slices.empty() && base.has_clouds())
    configs = each_of(configs, sweep.cloud_slices, 0u, always,
                      [](Config& k, uint32_t v) { k.cloud_n = v; });
  if (!sweep.shadow_map_sizes.empty() && base.has_terrain())
    configs = each_of(configs, sweep.shadow_map_sizes, 0u, always,
                      [](Config& k, uint32_t v) { k.shadow_n = v; });
  // The methods with a reduced scale at each --shaft-scale; the others at full resolution.
  configs = each_of(
      configs, sweep.shaft_scales, 1.0,
      [](const Config& k) { return shaft_method_traits(k.method).reduced_scale; },
      [](Config& k, double v) { k.scale = v; });
  if (!sweep.format_sweep
           .empty()) {  // each configuration whose frame has the image, at each format
    const std::string& last = sweep.format_sweep.back();
    const std::string image = last.substr(0, last.find('='));
    configs = each_of(
        configs, sweep.format_sweep, std::string(),
        [&](const Config& k) { return frame_has_image(base, k, image); },
        [](Config& k, const std::string& v) { k.format_override = v; });
  }
  // The methods with a cull mask, at full scale, with and without it, as asked.
  configs = each_of(
      configs, sweep.cull_settings, true,
      [](const Config& k) { return shaft_method_traits(k.method).cull_mask && k.scale == 1.0; },
      [](Config& k, bool v) { k.cull = v; });
  // The methods with slab offsets, at full scale, at each slab-offset setting
  // (a reduced scale keeps the midpoints: passes/shafts.cpp says why).
  configs = each_of(
      configs, sweep.offsets_settings, sweep.offsets_settings.front(),
      [](const Config& k) { return shaft_method_traits(k.method).slab_offsets && k.scale == 1.0; },
      [](Config& k, SliceOffsets v) { k.offsets = v; });
  // Epipolar sampling (the method of the epipolar passes) with and without the min/max trees.
  configs = each_of(
      configs, sweep.trees_settings, bool(sweep.trees_settings.front()),
      [](const Config& k) { return shaft_method_traits(k.method).passes == ShaftPasses::Epipolar; },
      [](Config& k, bool v) { k.trees = v; });
  return configs;
}

FrameSpec config_spec(const FrameSpec& base, const Config& config) {
  FrameSpec spec = base;
  spec.shaft_method = config.method;
  if (uint32_t* count = shaft_count(spec, config.method); count && config.n) *count = config.n;
  if (config.cloud_n) spec.cloud_slices = config.cloud_n;
  if (config.shadow_n) spec.shadow_map_size = config.shadow_n;
  spec.shaft_scale = config.scale;
  spec.shaft_cull = config.cull;
  spec.slice_offsets = config.offsets;
  spec.epipolar_trees = config.trees;
  if (!config.format_override.empty())
    spec.image_formats.push_back(
        cli::parse_image_format("--image-format-sweep", config.format_override));
  return spec;
}

}  // namespace shafts
