// `shafts bench`'s command line, read into a plain struct: the scenes, the
// frame size and counts, the settings every configuration shares and the
// sweep (sweep.h) that multiplies them into configurations.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "bench/sweep.h"
#include "engine/frame/frame.h"
#include "engine/vk/device.h"

namespace shafts {

struct BenchOptions {
  // The scene files in the order the reports list them: valley and cumulus
  // (valley alone with --quick) unless --only, then those given.
  std::vector<std::string> scenes;
  std::string out_dir;  // empty: print the table only
  std::string device;   // the Vulkan device's number or name; empty: a GPU if there is one
  CapabilityMask device_without = 0;  // capabilities treated as absent (--device-without)
  uint32_t width = 640, height = 480;
  int frames = 20, warmup = 2;
  uint32_t reference_steps = 1024;  // the converged ray-marched reference's steps
  // Each scene's cloud volume resampled to these dims first; none: as stored.
  std::optional<glm::uvec3> volume_dims;
  // Shared by every configuration (as `render` takes them).
  ShaftDensity density = ShaftDensity::Constant;
  std::vector<std::pair<std::string, std::string>> image_formats;  // --image-format
  bool aliasing = true;
  bool measure_floors = false;  // --floors
  Sweep sweep;
};

// The options of `args` (after `bench`); nullopt when --help or --version
// was printed instead. Throws cli::UsageError on a bad argument.
std::optional<BenchOptions> parse_bench_options(const std::vector<std::string>& args);

}  // namespace shafts
