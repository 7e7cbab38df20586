// The bench's configurations: each scene's frame without shafts, then every
// method at each of its counts, multiplied out by the sweeps that apply to it
// (cloud slices, shadow-map size, shaft scale, image format, cull mask, slab
// offsets, epipolar trees), in the order the reports list them.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/frame/frame.h"

namespace shafts {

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
  std::string label() const;
  // The swept settings' values as `render` takes them ("": the sweep was not
  // given), in the order the label lists them.
  std::vector<std::pair<const char*, std::string>> swept() const;
};

// What the bench sweeps (its options; options.h fills it).
struct Sweep {
  // The methods in --methods order; the frame without shafts is always measured.
  std::vector<ShaftMethod> methods;
  std::vector<uint32_t> slices;            // the slice methods' counts
  std::vector<uint32_t> march_steps;       // raymarch
  std::vector<uint32_t> froxel_depths;     // froxel
  std::vector<uint32_t> epipolar_samples;  // epipolar
  std::vector<uint32_t> cloud_slices;      // empty: each scene's own
  std::vector<uint32_t> shadow_map_sizes;  // empty: the default
  std::vector<double> shaft_scales;
  std::vector<bool> cull_settings;
  std::vector<SliceOffsets> offsets_settings;
  std::vector<bool> trees_settings;
  std::vector<std::string> format_sweep;  // "NAME=FORMAT" each, "" first (as declared)

  // The counts a method is measured at: its own setting's, else the slices'.
  const std::vector<uint32_t>& counts_of(ShaftMethod m) const;
};

// The configurations of the scene whose frame is `base`, each sweep applied
// where the configuration has what it is about.
std::vector<Config> configurations(const Sweep& sweep, const FrameSpec& base);

// `base` with the configuration's method, count and swept settings.
FrameSpec config_spec(const FrameSpec& base, const Config& config);

}  // namespace shafts
