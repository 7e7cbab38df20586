// What the bench measures of each configuration: the frame's per-pass GPU
// times and wall-clock times over the counted frames, its device memory
// peak, one frame's pass counters, and its image's errors against a
// converged ray march. Configurations are rendered interleaved (frame i of
// every configuration before frame i + 1), so a ratio between them is
// measured under the same machine load.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bench/floors.h"
#include "bench/options.h"
#include "bench/sweep.h"
#include "engine/frame/renderer.h"

namespace shafts {

// Median, min and max of the counted frames' values.
struct Stats {
  double median = 0, min = 0, max = 0;
  size_t n = 0;
};
Stats stats_of(std::vector<double> v);

struct Errors {
  double rel_rmse = 0;         // over the image, linear radiance
  double rel_rmse_shafts = 0;  // over the pixels the shadows change by > 1%
  double max_abs = 0;
  double psnr = 0;  // after the tonemap, 8-bit
};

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

// Every configuration of every scene of `options`, in the order the reports
// list them (the scenes in order, each scene's configurations as
// configurations() lists them).
std::vector<Measured> measure_scenes(Renderer& renderer, const BenchOptions& options);

// The scene's name in the reports: the file's stem.
std::string scene_name(const std::string& path);

// The configuration the goals and the fps table are defined with: `scene`,
// `method` at `n`, full resolution, the cull mask, no format override and
// slab offsets `offsets`; null when the run did not measure it.
const Measured* find_measured(const std::vector<Measured>& results, const std::string& scene,
                              ShaftMethod method, uint32_t n, SliceOffsets offsets);

// The counts of the shafts' slice passes (graphics passes whose names start
// with "shafts"), summed: fragments shaded and fragments that contribute
// (the slices discard a fragment whose shield is zero, so what the
// occlusion query counts is what changes the image). -1 where not counted.
struct SliceCounts {
  int64_t shaded = -1, contributing = -1;
  double fraction() const { return shaded > 0 ? double(contributing) / double(shaded) : -1; }
};
SliceCounts slice_counts(const Measured& x);
// The terrain pass's fragments shaded; -1 where not counted.
int64_t terrain_fragments(const Measured& x);

// Per counted frame, the summed GPU ms of the passes whose names start with
// `prefix` ("shafts": every shafts pass, the ray march's shafts_raymarch too;
// "cloud": the cloud passes).
std::vector<double> frame_ms_of_passes(const Measured& x, const std::string& prefix);

// A whole run, as the reports and the goals read it.
struct BenchRun {
  BenchOptions options;
  std::string device;            // the device's name and driver
  std::string host;              // host_description (engine/core/host.h)
  std::string started;           // when the run started, UTC, ISO 8601
  std::optional<Floors> floors;  // --floors
  std::vector<Measured> results;
};

}  // namespace shafts
