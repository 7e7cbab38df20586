#include "bench/goals.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace shafts {
namespace {

// 3 significant digits, never 1e+03.
std::string number(double v, int digits = 3) {
  std::ostringstream o;
  if (std::abs(v) >= 1000)
    o << std::fixed << std::setprecision(0) << v;
  else
    o << std::setprecision(digits) << v;
  return o.str();
}

std::string ms_text(double v) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(v < 100 ? 1 : 0) << v;
  return o.str();
}

// The goals as they are checked: the run they read and what they say.
struct GoalWriter {
  const BenchRun& run;
  std::ostringstream md;
  nlohmann::json json = nlohmann::json::array();

  // The goals are defined at 640x480.
  bool goal_size() const { return run.options.width == 640 && run.options.height == 480; }
  std::string size_note() const {
    return "the goals are at 640x480; this run is " + std::to_string(run.options.width) + "x" +
           std::to_string(run.options.height);
  }
  std::string density_note() const {
    return run.options.density == ShaftDensity::Local ? "local density"
                                                      : "the paper's constant density";
  }
  // Where a run measures both slab offsets (--slice-offsets midpoint,interleaved)
  // the full-resolution goals are given for each: the paper's midpoints and
  // render's default, interleaved offsets with the blur.
  std::string offsets_note(SliceOffsets o) const {
    if (run.options.sweep.offsets_settings.size() < 2) return std::string();
    return std::string(o == SliceOffsets::Midpoint ? ", the paper's midpoints"
                                                   : ", interleaved offsets, render's default");
  }

  // One goal: value against target, higher or lower is better.
  void goal(const std::string& what, double got, double want, bool higher_is_better,
            const std::string& unit) {
    bool met = higher_is_better ? got >= want : got <= want;
    double by = higher_is_better ? want / std::max(got, 1e-12) : got / std::max(want, 1e-12);
    // A target of zero (no clamped pixel) has no ratio: the miss is the difference.
    const bool by_difference = !met && want == 0;
    const nlohmann::json missed_by = met             ? nlohmann::json(1.0)
                                     : by_difference ? nlohmann::json()
                                                     : nlohmann::json(by);
    md << "- " << what << ": " << number(got) << unit << " (goal "
       << (higher_is_better ? "≥ " : "≤ ") << number(want) << unit << ") — "
       << (met             ? std::string("met")
           : by_difference ? "missed by " + number(got - want) + unit
                           : "missed by " + number(by) + "×")
       << "\n";
    json.push_back({{"goal", what},
                    {"value", got},
                    {"target", want},
                    {"higher_is_better", higher_is_better},
                    {"met", met},
                    {"missed_by_factor", missed_by}});
  }
  void not_measured(const std::string& what, const std::string& why) {
    md << "- " << what << ": not measured in this run (" << why << ")\n";
    json.push_back({{"goal", what}, {"measured", false}, {"why", why}});
  }
  // A configuration's fps and shafts-region error against the paper's
  // figures; the error only against the 1024-step reference it is defined with.
  void fps_and_error(const std::string& what, const Measured& x, double fps) {
    goal(what + ", fps", 1000 / stats_of(x.wall_ms).median, fps, true, " fps");
    const uint32_t steps = run.options.reference_steps;
    if (steps != 1024)
      not_measured(what + ", shafts-region relative RMSE against the 1024-step reference",
                   "this run's reference has " + std::to_string(steps) + " steps; its error is " +
                       number(x.err.rel_rmse_shafts));
    else
      goal(what + ", shafts-region relative RMSE", x.err.rel_rmse_shafts, 0.02, false, "");
  }
};

// 1. valley, the paper's method at n = 54: fps and error; beside it, the same
// at half resolution (--shaft-scale 0.5), against the same goals: the goals
// themselves are at full resolution.
void check_valley(GoalWriter& w) {
  for (SliceOffsets o : w.run.options.sweep.offsets_settings) {
    const std::string what =
        "valley, subtract n = 54 (" + w.density_note() + w.offsets_note(o) + ")";
    const Measured* v = find_measured(w.run.results, "valley", ShaftMethod::Subtract, 54, o);
    if (!w.goal_size())
      w.not_measured(what, w.size_note());
    else if (!v)
      w.not_measured(what, "needs valley with subtract at n = 54");
    else
      w.fps_and_error(what, *v, 11.4);
  }
  const std::string half =
      "valley, subtract n = 54 (" + w.density_note() + ") at --shaft-scale 0.5";
  const Measured* h = nullptr;
  for (const Measured& x : w.run.results)
    if (x.scene == "valley" && x.config.method == ShaftMethod::Subtract && x.config.n == 54 &&
        x.config.scale == 0.5)
      h = &x;
  if (!w.goal_size())
    w.not_measured(half, w.size_note());
  else if (!h)
    w.not_measured(half, "needs valley with subtract at n = 54 and --shaft-scale 0.5");
  else
    w.fps_and_error(half, *h, 11.4);
}

// 2. valley without shafts: the frame wall time of the shafts-free
// configuration, whose counted frames repeat one camera and sun (steady).
void check_valley_without_shafts(GoalWriter& w) {
  const std::string what = "valley without shafts, steady frame wall ms";
  const Measured* v = find_measured(w.run.results, "valley", ShaftMethod::None, 0,
                                    w.run.options.sweep.offsets_settings.front());
  if (!w.goal_size())
    w.not_measured(what, w.size_note());
  else if (!v)
    w.not_measured(what, "needs valley");
  else
    w.goal(what, stats_of(v->wall_ms).median, 40.0, false, " ms");
}

// 3. cumulus full frame, 83 cloud slices, subtract n = 83.
void check_cumulus(GoalWriter& w) {
  for (SliceOffsets o : w.run.options.sweep.offsets_settings) {
    const std::string what = "cumulus full frame (83 cloud slices), subtract n = 83 (" +
                             w.density_note() + w.offsets_note(o) + ")";
    const Measured* cu = nullptr;
    for (const Measured& x : w.run.results)
      if (x.scene == "cumulus" && x.config.method == ShaftMethod::Subtract && x.config.n == 83 &&
          x.cloud_slices == 83 && x.config.scale == 1.0 && x.config.cull && x.config.offsets == o &&
          x.config.format_override.empty())
        cu = &x;
    if (!w.goal_size()) {
      w.not_measured(what, w.size_note());
      continue;
    }
    if (!cu) {
      w.not_measured(what, "needs cumulus with subtract at n = 83 and 83 cloud slices");
      continue;
    }
    w.fps_and_error(what, *cu, 3.0);
    if (cu->clamped < 0)
      w.not_measured(what + ", clamped pixels", "no clamp count read back");
    else
      w.goal(what + ", clamped pixels", double(cu->clamped), 0.0, false, "");
  }
}

// A method's error-against-time front: its configurations (median frame wall
// ms, shafts-region relative RMSE) sorted by time, keeping a point only when
// its error is below that of every faster point (the least error the method
// reaches by that time). With --cloud-slices or --shadow-map-size, the
// front is at the first value given. Both slab offsets (--slice-offsets)
// are points of the subtract front: each is the paper's method, sampled at
// the slabs' middles or at interleaved offsets, and the front keeps
// whichever is more accurate by a given time. Wall time, not GPU time:
// lavapipe's timestamps under-report the ray march's compute pass.
using Front = std::vector<std::pair<double, const Measured*>>;  // (time, configuration)
Front error_front(const BenchRun& run, const std::string& name, ShaftMethod method) {
  const Sweep& s = run.options.sweep;
  Front pts;
  for (const Measured& x : run.results)
    if (x.scene == name && x.config.method == method && x.err.rel_rmse_shafts > 0 &&
        (x.config.cloud_n == 0 || x.config.cloud_n == s.cloud_slices.front()) &&
        (x.config.shadow_n == 0 || x.config.shadow_n == s.shadow_map_sizes.front()) &&
        x.config.scale == 1.0 && x.config.cull && x.config.format_override.empty())
      pts.push_back({stats_of(x.wall_ms).median, &x});
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  Front kept;
  for (const auto& p : pts)
    if (kept.empty() || p.second->err.rel_rmse_shafts < kept.back().second->err.rel_rmse_shafts)
      kept.push_back(p);
  return kept;
}

// The time along `front` at error e: interpolated between the two front
// points whose errors bracket e, linearly in (log error, log time), as these
// fronts are near straight lines on the bench's log-log plot; no
// extrapolation, so an error outside the front's measured range has no
// time (-1).
double time_at_error(const Front& front, double e) {
  for (size_t i = 0; i < front.size(); ++i) {
    const double e1 = front[i].second->err.rel_rmse_shafts, t1 = front[i].first;
    double t = -1;
    if (e == e1)
      t = t1;
    else if (i + 1 < front.size()) {
      const double e2 = front[i + 1].second->err.rel_rmse_shafts, t2 = front[i + 1].first;
      if (e1 > e && e > e2) {
        double a = std::log(e / e1) / std::log(e2 / e1);
        t = std::exp(std::log(t1) + a * (std::log(t2) - std::log(t1)));
      }
    }
    if (t > 0) return t;
  }
  return -1;
}

// Why fronts that do not overlap in error give no speedup and, if each front
// goes on the way it points, the bound that is still known: the ray march's
// fastest point is more accurate than every subtract point, so at subtract's
// errors it would take at most that time (or, the other way, at least its
// slowest time).
std::string no_overlap_why(const Front& sub, const Front& march) {
  std::ostringstream why;
  why << "the fronts do not overlap in error: subtract "
      << number(sub.back().second->err.rel_rmse_shafts) << "–"
      << number(sub.front().second->err.rel_rmse_shafts) << ", raymarch "
      << number(march.back().second->err.rel_rmse_shafts) << "–"
      << number(march.front().second->err.rel_rmse_shafts);
  const auto& [t_fast, fast] = march.front();
  const auto& [t_slow, slow] = march.back();
  if (fast->err.rel_rmse_shafts < sub.back().second->err.rel_rmse_shafts) {
    double bound = 0;
    for (const auto& [t_sub, x] : sub) bound = std::max(bound, t_fast / t_sub);
    why << "; the ray march's fastest (" << fast->config.label() << ", " << ms_text(t_fast)
        << " ms) is already more accurate than every subtract configuration, so at their "
           "errors the speedup is at most "
        << number(bound) << "×; fewer --steps would measure it";
  } else if (slow->err.rel_rmse_shafts > sub.front().second->err.rel_rmse_shafts) {
    double bound = 1e300;
    for (const auto& [t_sub, x] : sub) bound = std::min(bound, t_slow / t_sub);
    why << "; the ray march's slowest (" << slow->config.label() << ", " << ms_text(t_slow)
        << " ms) is less accurate than every subtract configuration, so the speedup is at "
           "least "
        << number(bound) << "×; more --steps would measure it";
  }
  return why.str();
}

// 4. At equal shafts-region error, the paper's method (subtract) >= 3x
// faster than the ray march, over whole fronts, not one slice count. For
// each point of the subtract front with a ray-march time at its error,
// speedup = ray-march time / subtract time; the goal's value is the largest
// of them (the paper's method at its best operating point), named with its
// n and error.
void check_speedup_at_equal_error(GoalWriter& w, const std::string& scene) {
  const std::string name = scene_name(scene);
  const std::string what = name + ", at equal shafts-region error, ray march time / subtract time";
  const std::vector<ShaftMethod>& methods = w.run.options.sweep.methods;
  const bool has_sub = std::count(methods.begin(), methods.end(), ShaftMethod::Subtract);
  const bool has_march = std::count(methods.begin(), methods.end(), ShaftMethod::RayMarch);
  if (!has_sub || !has_march) {
    w.not_measured(what, "needs both subtract and raymarch in --methods");
    return;
  }
  const Front sub = error_front(w.run, name, ShaftMethod::Subtract);
  const Front march = error_front(w.run, name, ShaftMethod::RayMarch);
  if (sub.empty() || march.empty()) {
    w.not_measured(what, "no configuration with a non-zero shafts-region error");
    return;
  }
  double best = -1, best_err = 0;
  const Measured* best_at = nullptr;
  for (const auto& [t_sub, x] : sub) {
    const double e = x->err.rel_rmse_shafts;
    const double t_march = time_at_error(march, e);
    if (t_march > 0 && t_march / t_sub > best) {
      best = t_march / t_sub;
      best_err = e;
      best_at = x;
    }
  }
  if (!best_at)
    w.not_measured(what, no_overlap_why(sub, march));
  else
    w.goal(what + " (best at " + best_at->config.label() + ", error " + number(best_err) + ")",
           best, 3.0, true, "×");
}

// Beside the goals: the paper's method against its baseline (Dobashi 2002)
// at equal slice count, the shafts step itself: its passes' GPU time, paired
// frame by frame (the slice passes are graphics passes, whose timestamps
// lavapipe does report).
void check_against_baseline(GoalWriter& w) {
  const SliceOffsets offsets = w.run.options.sweep.offsets_settings.front();
  for (uint32_t n : w.run.options.sweep.slices)
    if (const Measured* a =
            find_measured(w.run.results, "valley", ShaftMethod::Subtract, n, offsets))
      if (const Measured* b =
              find_measured(w.run.results, "valley", ShaftMethod::FullVolume, n, offsets)) {
        std::vector<double> ta = frame_ms_of_passes(*a, "shafts"),
                            tb = frame_ms_of_passes(*b, "shafts"), ratio;
        for (size_t i = 0; i < std::min(ta.size(), tb.size()); ++i)
          ratio.push_back(tb[i] / std::max(ta[i], 1e-9));
        w.goal("valley n = " + std::to_string(n) +
                   ", fullvolume / subtract GPU time of the shafts passes",
               stats_of(ratio).median, 2.0, true, "×");
      }
}

}  // namespace

GoalChecks check_goals(const BenchRun& run) {
  GoalWriter w{run};
  w.md << "\n## Goals\n\n";
  check_valley(w);
  check_valley_without_shafts(w);
  check_cumulus(w);
  for (const std::string& scene : run.options.scenes) check_speedup_at_equal_error(w, scene);
  check_against_baseline(w);
  return {w.md.str(), w.json};
}

}  // namespace shafts
