#include "engine/app/render_scale.h"

#include <algorithm>
#include <cmath>

namespace shafts {

namespace {
// A frame this close to the full pixel count counts as full resolution.
constexpr double kFull = 1.0 - 1e-9;
}  // namespace

const std::array<double, RenderScaleController::kSteps>& RenderScaleController::ladder() {
  static const std::array<double, kSteps> steps = [] {
    std::array<double, kSteps> s{};
    for (int k = 0; k < kSteps; ++k) s[size_t(k)] = std::exp2(-k / 4.0);
    return s;
  }();
  return steps;
}

void RenderScaleController::observe(double pixel_fraction, double ms) {
  if (!(pixel_fraction > 0) || !(ms >= 0) || !std::isfinite(ms)) return;
  pixel_fraction = std::min(pixel_fraction, 1.0);
  if (pixel_fraction >= kFull) full_ms_ = ms;
  recent_.push_back({pixel_fraction, ms});
  if (recent_.size() > kHistory) recent_.erase(recent_.begin());
  choose();
}

void RenderScaleController::seed(double full_ms) {
  if (!(full_ms >= 0) || !std::isfinite(full_ms) || !recent_.empty()) return;
  seed_ms_ = full_ms;
  choose();
}

void RenderScaleController::choose() {
  if (!(budget_ms_ > 0)) {  // no budget: full resolution
    step_ = 0;
    return;
  }
  auto predicted = [&](int step) {
    double s = ladder()[size_t(step)];
    return predicted_ms(s * s);
  };
  // The largest scale predicted within `limit` (the smallest one when none is).
  auto largest_within = [&](double limit) {
    int k = 0;
    while (k + 1 < kSteps && predicted(k) > limit) ++k;
    return k;
  };
  if (predicted(step_) > budget_ms_) {
    step_ = largest_within(budget_ms_);
  } else {
    int up = largest_within(kRaiseBelow * budget_ms_);
    if (up < step_) step_ = up;
  }
}

double RenderScaleController::predicted_ms(double pixel_fraction) const {
  if (recent_.empty()) return seed_ms_ >= 0 ? seed_ms_ * pixel_fraction : 0;
  std::vector<double> p;
  for (const Sample& s : recent_) {
    // The line through this frame and the last full-resolution one: its
    // slope is the time per unit of pixel fraction, at most what leaves no
    // negative fixed part (ms / fraction: proportional, also what is assumed
    // without a usable full-resolution frame).
    double per_full = s.ms / s.fraction;
    double slope = full_ms_ > s.ms && s.fraction < kFull
                       ? std::min((full_ms_ - s.ms) / (1.0 - s.fraction), per_full)
                       : per_full;
    p.push_back(s.ms + slope * (pixel_fraction - s.fraction));
  }
  std::nth_element(p.begin(), p.begin() + p.size() / 2, p.end());
  return p[p.size() / 2];
}

ScaledSize scaled_size(uint32_t full_width, uint32_t full_height, double scale) {
  auto side = [&](uint32_t n) { return uint32_t(std::max(1.0, std::round(double(n) * scale))); };
  return {side(full_width), side(full_height)};
}

}  // namespace shafts
