// `shafts bench`: reproduces the paper's fps-against-slice-count table and
// reports error against run time for the paper's method (subtract, fp16 and
// fp32 accumulation), its baseline (Dobashi 2002: slices through the whole
// view volume) and the per-pixel ray march at several step counts, all against
// a converged ray march. Per-pass GPU times (timestamp queries) and wall-clock
// frame times are medians with min and max over the counted frames; methods are
// rendered interleaved (frame i of every method before frame i + 1), so a
// ratio between methods is measured under the same machine load. It measures;
// it never fails on speed.
//
// The parts: options.h (the command line), sweep.h (the configurations),
// measure.h (rendering, timing, errors), report.h (results.{md,csv,json}),
// goals.h (the goal checks), floors.h (--floors).
#include "bench/bench.h"

#include <ctime>
#include <iostream>

#include "bench/goals.h"
#include "bench/options.h"
#include "bench/report.h"
#include "engine/core/host.h"

namespace shafts {
namespace {

// Now, UTC, ISO 8601: when the run started, for the reports.
std::string utc_now() {
  std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return std::string(buf);
}

}  // namespace

int run_bench(const std::vector<std::string>& args) {
  std::optional<BenchOptions> options = parse_bench_options(args);
  if (!options) return 0;
  BenchRun run;
  run.options = std::move(*options);
  run.started = utc_now();
  DeviceOptions dopt;
  dopt.selector = run.options.device;
  dopt.without = run.options.device_without;
  Renderer renderer(dopt);
  // The floors are timestamp intervals: a device without timestamps has none
  // (the report says so), and the rest of the run goes on.
  if (run.options.measure_floors && !has_capability(renderer.device(), Capability::Timestamps)) {
    std::cerr << "bench: no floors: the device has no timestamps\n";
  } else if (run.options.measure_floors) {
    std::cerr << "bench: floors\n";
    run.floors = measure_floors(renderer.device(), run.options.width, run.options.height,
                                run.options.warmup, run.options.frames);
  }
  run.results = measure_scenes(renderer, run.options);
  run.device = device_description(renderer.device());
  run.host = host_description(host_info());

  const GoalChecks goals = check_goals(run);
  const std::string md = markdown_report(run) + goals.markdown;
  nlohmann::json json = json_report(run);
  json["goals"] = goals.json;
  std::cout << md;
  if (!run.options.out_dir.empty()) write_reports(run.options.out_dir, md, csv_report(run), json);
  return 0;
}

}  // namespace shafts
