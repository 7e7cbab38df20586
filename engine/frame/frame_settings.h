// The names and bounds of frame settings, for the settings registry
// (engine/app/settings.cpp) that the command line, the batch manifests and
// the bench take them from.
#pragma once
#include <string>
#include <vector>

#include "engine/frame/frame.h"
#include "engine/scene/scene_limits.h"

namespace shafts {

// The shaft methods as `--method` and a manifest's `method` spell them
// (shaft_method_name), in the order help texts list them (kShaftMethods).
inline std::vector<std::string> shaft_method_names() {
  std::vector<std::string> names;
  for (ShaftMethod m : kShaftMethods) names.push_back(shaft_method_name(m));
  return names;
}

// I_v's densities as `--shaft-density` and a manifest's `shaft_density` spell them.
inline std::vector<std::string> shaft_density_names() {
  return {shaft_density_name(ShaftDensity::Constant), shaft_density_name(ShaftDensity::Local)};
}

// Where the slices sample their slab, as `--slice-offsets` and a manifest's
// `slice_offsets` spell it.
inline std::vector<std::string> slice_offsets_names() {
  return {slice_offsets_name(SliceOffsets::Interleaved),
          slice_offsets_name(SliceOffsets::Midpoint)};
}

// Shaft and cloud slice counts: 1 .. kMaxSlices (the limit the scene loader
// applies to the scene's own shaft_slices and cloud_slices).
inline constexpr int kMinSlices = 1;
inline constexpr int kMaxSliceSetting = int(kMaxSlices);

// The clouds' ambient term (FrameSpec::cloud_ambient): >= 0, as in a scene.
inline constexpr double kMaxCloudAmbient = 1e6;
// The terrain's ambient term (FrameSpec::terrain_ambient): >= 0, as in a scene.
inline constexpr double kMaxTerrainAmbient = 1e6;

}  // namespace shafts
