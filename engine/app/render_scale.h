// The viewer's render scale while the view moves (engine/app/viewer.cpp):
// each moving frame is the same frame at scale × the window's size in each
// direction, with the scale chosen so that the frame holds a time budget;
// when the view is still the viewer renders one frame at full resolution.
//
// Cost model. A frame's time is NOT proportional to its pixel count. Measured
// with `view --width 800 --height 450 --scale S --frames 6` (mean render wall
// of frames 2-6, a 2-core lavapipe shared with three builds, so about 6x
// slower than quiet), S = 1, 0.5, 0.25, 0.125:
//   cumulus 8977, 3111, 1797, 1505 ms;  valley 5253, 2013, 901, 647 ms.
// At 1/64 of the pixels the frame still takes 12-17% of the full one: the
// shadow map (2048², whatever the output size) took 300-450 ms at every
// scale and the terrain's 73k triangles 120-170 ms at 1/8. A time linear in
// the pixel fraction f, t = a + b f, fits within 15% (valley from the 1 and
// 1/8 points: a = 574, b = 4679, predicting 1744 and 866 ms at 1/2 and 1/4,
// measured 2013 and 901), where the proportional model predicts 1313 and 328.
// So the controller predicts a scale's time from two points: a recent frame
// at its own scale, and the last full-resolution frame (the viewer renders
// one whenever the view stops), joined by a line. Without a full-resolution
// frame, from one, or when the full-resolution frame took no longer than the
// reduced one (it is from a view that cost less), it assumes a = 0
// (proportional), which the next measured frame corrects. Each prediction is
// the median of those from the last kHistory frames, so that one frame slowed
// by something else (the machine is shared; a new size makes the renderer's
// images again) moves it by no more than a step.
//
// The scale comes from a fixed ladder of steps of 2^(1/4) (√2 in pixels)
// from 1 down to 1/8, so that the renderer's transient images, which are made
// again when the size changes, come in a few sizes only. Hysteresis: the
// scale drops as soon as the prediction at the current one exceeds the
// budget, to the largest that fits it, and rises only to a scale predicted to
// take at most kRaiseBelow of it: a scale that has just dropped is predicted
// over the budget one step up, and one that has just risen is within it.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace shafts {

class RenderScaleController {
 public:
  // 2^(-k/4), k = 0..12: 1, 0.841, 0.707, ..., 0.149, 0.125.
  static constexpr int kSteps = 13;
  static const std::array<double, kSteps>& ladder();
  // A scale rises only when the prediction at the higher one is at most this
  // fraction of the budget (and drops when the current one's exceeds it).
  static constexpr double kRaiseBelow = 0.8;
  static constexpr std::size_t kHistory = 3;

  explicit RenderScaleController(double budget_ms = 100) : budget_ms_(budget_ms) {}

  double budget_ms() const { return budget_ms_; }
  // Takes effect at the next observe(); 0 or less: no budget, full resolution.
  void set_budget_ms(double ms) { budget_ms_ = ms; }

  // The scale for the next moving frame: 1 until a frame has been observed
  // or seeded.
  double scale() const { return ladder()[size_t(step_)]; }

  // A full-resolution frame's time that is not representative (the viewer's
  // first frame also makes the pipelines and the persistent tables): chooses
  // the first scale, proportionally, and is forgotten at the first observe().
  void seed(double full_ms);

  // A frame that took `ms` at `pixel_fraction` of the full frame's pixels
  // (its width × height over the full one's; a full-resolution frame is 1).
  // Updates the model and the scale.
  void observe(double pixel_fraction, double ms);

  // The predicted time of a frame at `pixel_fraction`; 0 before any frame.
  double predicted_ms(double pixel_fraction) const;

 private:
  struct Sample {
    double fraction, ms;
  };
  double budget_ms_;
  int step_ = 0;
  void choose();
  std::vector<Sample> recent_;  // the last kHistory frames, oldest first
  double seed_ms_ = -1;         // seed(); -1: none
  double full_ms_ = -1;         // the last full-resolution frame's time; -1: none yet
};

// The size of a frame at `scale` of full_width × full_height: each side
// rounded to the nearest pixel, at least 1.
struct ScaledSize {
  uint32_t width = 1, height = 1;
};
ScaledSize scaled_size(uint32_t full_width, uint32_t full_height, double scale);

}  // namespace shafts
