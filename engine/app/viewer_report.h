// The viewer's frame times, kept for the panel and for what a run prints at
// exit: the final view (as `shafts render` options) and the times by kind
// of frame (engine/app/README.md, "The viewer").
#pragma once
#include <map>
#include <string>
#include <vector>

#include "engine/frame/frame.h"
#include "engine/frame/renderer.h"
#include "engine/vk/device.h"

namespace shafts {

// How a rendered frame was drawn (engine/app/README.md, "The viewer"): moving at the reduced
// scale, or still at full resolution.
enum class RenderedKind { Moving, Still };

struct PassStat {
  double last = 0, avg = 0;  // avg: running, for the panel
  double sum = 0;  // over the full-resolution frames after the first, for the exit summary
  int count = 0;
  double moving_sum = 0;  // over the moving (reduced) frames
  int moving_count = 0;
  bool seen = false;  // in the last rendered frame
};

struct FrameTimes {
  std::map<std::string, PassStat> passes;
  std::vector<std::string> pass_order;  // as the passes first ran
  double frame_ms = 0, frame_ms_avg = 0, wall_ms_avg = 0, wall_ms_sum = 0;
  int wall_count = 0;
  // Per kind of frame, for the exit summary: render wall ms of the moving
  // frames and their scales, of the still (full-resolution) frames after the
  // first, and how many frames were shown again without a render.
  std::vector<double> moving_ms, moving_scales, still_ms;
  double first_ms = 0;
  int idle_frames = 0;
};

// The time between frame `frame` and the one before it (none before the first).
void add_frame_interval(FrameTimes& t, uint32_t frame, double seconds);

// A rendered frame's render call time `render_ms` and its per-pass GPU
// times: `first` is the run's first render, `full` whether it was drawn at
// full resolution, `scale` its width over the full frame's.
void add_rendered_frame(FrameTimes& t, const RenderResult& r, uint32_t frame, RenderedKind kind,
                        bool first, bool full, double render_ms, double scale);

// The exit summary: the per-pass means and the render call times by kind of
// frame; nothing when no pass was timed.
void print_frame_times(const FrameTimes& t, double budget_ms);

// The options that make `shafts render` draw `s` (settings.h) from the scene
// of `base` (the frame the command line made), on the device the viewer
// used (`selector`, "": the default).
std::string final_view_text(const FrameSpec& s, const FrameSpec& base, const std::string& selector);

}  // namespace shafts
