#include "engine/app/viewer_report.h"

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "engine/app/settings.h"

namespace shafts {
namespace {

// "median M (min A, max B)" of a non-empty list, with `digits` decimals.
std::string spread_text(std::vector<double> v, int digits) {
  std::sort(v.begin(), v.end());
  double median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << "median " << median << " (min " << v.front()
    << ", max " << v.back() << ")";
  return o.str();
}

}  // namespace

void add_frame_interval(FrameTimes& t, uint32_t frame, double seconds) {
  if (frame == 0) return;
  t.frame_ms = seconds * 1000.0;
  t.frame_ms_avg = t.frame_ms_avg == 0 ? t.frame_ms : 0.9 * t.frame_ms_avg + 0.1 * t.frame_ms;
}

void add_rendered_frame(FrameTimes& t, const RenderResult& r, uint32_t frame, RenderedKind kind,
                        bool first, bool full, double render_ms, double scale) {
  if (first) {
    t.first_ms = render_ms;
  } else if (kind == RenderedKind::Moving) {
    t.moving_ms.push_back(render_ms);
    t.moving_scales.push_back(scale);
  } else {
    t.still_ms.push_back(render_ms);
  }
  // Per-pass GPU times: the last frame's, and an average over ~20 frames;
  // the exit summary's means are over the full-resolution frames.
  for (const PassTime& p : r.pass_ms) {
    PassStat& st = t.passes[p.pass];
    if (std::find(t.pass_order.begin(), t.pass_order.end(), p.pass) == t.pass_order.end())
      t.pass_order.push_back(p.pass);
    st.avg = st.seen ? 0.95 * st.avg + 0.05 * p.ms : p.ms;
    st.last = p.ms;
    st.seen = true;
    if (frame > 0 && full) {  // the first frame also compiles every pipeline
      st.sum += p.ms;
      ++st.count;
    }
    if (kind == RenderedKind::Moving) {
      st.moving_sum += p.ms;
      ++st.moving_count;
    }
  }
  for (const std::string& name : t.pass_order) {  // passes not in this frame
    bool present = false;
    for (const PassTime& p : r.pass_ms) present = present || p.pass == name;
    if (!present) t.passes[name].seen = false;
  }
  t.wall_ms_avg = t.wall_ms_avg == 0 ? r.wall_ms : 0.9 * t.wall_ms_avg + 0.1 * r.wall_ms;
  if (frame > 0 && full) {
    t.wall_ms_sum += r.wall_ms;
    ++t.wall_count;
  }
}

namespace {

void print_pass_times(const FrameTimes& t) {
  // Means over the full-resolution frames after the first; a pass that ran
  // only in the first frame (the persistent tables), or a run with no
  // other full-resolution frame, shows that frame's time.
  std::cout << "GPU ms per pass (mean over the full-resolution frames after frame 1):" << std::fixed
            << std::setprecision(3);
  for (const std::string& name : t.pass_order) {
    const PassStat& st = t.passes.at(name);
    std::cout << " " << name << " " << (st.count ? st.sum / st.count : st.last)
              << (st.count ? "" : " (frame 1)");
  }
  if (t.wall_count) std::cout << "; render wall " << t.wall_ms_sum / t.wall_count;
  std::cout << std::defaultfloat << "\n";
  if (!t.moving_ms.empty()) {
    // Per moving frame: a pass that runs in some of them only (a
    // persistent table made again) counts with its share.
    std::cout << "GPU ms per pass (per moving frame, " << t.moving_ms.size()
              << " frames):" << std::fixed << std::setprecision(3);
    for (const std::string& name : t.pass_order) {
      const PassStat& st = t.passes.at(name);
      if (st.moving_count)
        std::cout << " " << name << " " << st.moving_sum / double(t.moving_ms.size())
                  << (st.moving_count < int(t.moving_ms.size())
                          ? " (in " + std::to_string(st.moving_count) + ")"
                          : "");
    }
    std::cout << std::defaultfloat << "\n";
  }
}

// Render call times by kind of frame (engine/app/README.md, "The viewer").
void print_render_times(const FrameTimes& t, double budget_ms) {
  std::cout << "frames: first " << std::fixed << std::setprecision(1) << t.first_ms << " ms";
  if (!t.moving_ms.empty()) {
    int changes = 0;  // between consecutive moving frames: the hysteresis at work
    for (size_t i = 1; i < t.moving_scales.size(); ++i)
      changes += t.moving_scales[i] != t.moving_scales[i - 1];
    std::cout << "; moving " << t.moving_ms.size() << ", scale " << spread_text(t.moving_scales, 3)
              << " (" << changes << " changes), " << spread_text(t.moving_ms, 1) << " ms";
  }
  if (!t.still_ms.empty())
    std::cout << "; still (full resolution) " << t.still_ms.size() << ", "
              << spread_text(t.still_ms, 1) << " ms";
  std::cout << "; shown again without a render " << t.idle_frames << std::defaultfloat
            << std::setprecision(6) << " (budget " << budget_ms << " ms)\n";
}

}  // namespace

void print_frame_times(const FrameTimes& t, double budget_ms) {
  if (t.pass_order.empty() && t.first_ms == 0) return;  // nothing was rendered
  if (t.pass_order.empty())                             // frames were rendered, none had pass times
    std::cout << "GPU ms per pass: none (the device has no timestamps)\n";
  else
    print_pass_times(t);
  print_render_times(t, budget_ms);
}

std::string final_view_text(const FrameSpec& s, const FrameSpec& base,
                            const std::string& selector) {
  const FrameSpec scene_frame = base.scene ? spec_from_scene(base.scene) : sky_frame();
  return (selector.empty() ? "" : "--device '" + selector + "' ") + final_view_args(s, scene_frame);
}

}  // namespace shafts
