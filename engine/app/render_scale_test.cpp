// RenderScaleController: the viewer's render scale while the view moves.
// Frames are simulated by a cost function of the pixel fraction; the
// controller sees only what a frame took at the scale it asked for.
#include "engine/app/render_scale.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace shafts {
namespace {

using Cost = std::function<double(double pixel_fraction, int frame)>;

struct Frames {
  std::vector<double> scales, ms;  // per frame: the scale used and what the frame took
  int changes = 0;
};

// `frames` moving frames, each rendered at the controller's scale.
Frames simulate(RenderScaleController& c, int frames, const Cost& cost) {
  Frames r;
  for (int i = 0; i < frames; ++i) {
    double s = c.scale(), f = s * s, ms = cost(f, i);
    if (!r.scales.empty() && s != r.scales.back()) ++r.changes;
    r.scales.push_back(s);
    r.ms.push_back(ms);
    c.observe(f, ms);
  }
  return r;
}

TEST(RenderScale, LadderGoesFromFullToAnEighthInQuarterOctaves) {
  const auto& l = RenderScaleController::ladder();
  ASSERT_EQ(l.size(), 13u);
  EXPECT_EQ(l.front(), 1.0);
  EXPECT_DOUBLE_EQ(l.back(), 0.125);
  for (size_t k = 1; k < l.size(); ++k) EXPECT_NEAR(l[k - 1] / l[k], std::exp2(0.25), 1e-12);
}

TEST(RenderScale, StartsAtFullResolutionAndPicksTheLargestScaleThatFits) {
  RenderScaleController c(100);
  EXPECT_EQ(c.scale(), 1.0);
  // A full frame of 1.4 s (cumulus at 800x450 on a 2-core lavapipe), cost
  // proportional to the pixels: 0.297² × 1400 = 124 ms does not fit, 0.25²
  // × 1400 = 87.5 ms does.
  Frames r = simulate(c, 40, [](double f, int) { return 1400 * f; });
  EXPECT_EQ(r.scales[0], 1.0);
  EXPECT_DOUBLE_EQ(r.scales[1], 0.25);
  EXPECT_EQ(r.changes, 1);
  EXPECT_LE(r.ms.back(), 100);
  EXPECT_DOUBLE_EQ(c.predicted_ms(1), 1400);
}

TEST(RenderScale, AFixedCostIsLearntFromTheFullResolutionFrame) {
  // 30 ms whatever the size (a shadow map) on top of the per-pixel work: the
  // first drop, proportional, lands over the budget, and the line through
  // that frame and the full-resolution one then predicts the real times.
  RenderScaleController c(100);
  Cost cost = [](double f, int) { return 30 + 1370 * f; };
  Frames r = simulate(c, 40, cost);
  // The largest ladder scale whose real time fits: 0.210 (90.4 ms; 0.25 takes 115.6).
  double best = 0;
  for (double s : RenderScaleController::ladder())
    if (cost(s * s, 0) <= 100) best = std::max(best, s);
  EXPECT_NEAR(best, std::exp2(-9 / 4.0), 1e-12);
  EXPECT_DOUBLE_EQ(r.scales[1], 0.25);
  EXPECT_DOUBLE_EQ(r.scales[2], best);
  EXPECT_EQ(r.changes, 2);
  for (size_t i = 2; i < r.ms.size(); ++i) EXPECT_LE(r.ms[i], 100) << "frame " << i;
  EXPECT_NEAR(c.predicted_ms(0), 30, 1e-9);
}

TEST(RenderScale, RisesAsFarAsTheFixedCostAllows) {
  // 60 ms fixed + 600 ms at full resolution, moving at 1/8 (69.4 ms). Its
  // proportional estimate (69.4 × 64 = 4440 ms per full frame) predicts 98
  // ms at 0.149 and keeps 1/8; once the view has stopped and a full frame
  // (660 ms) was rendered, the line through both predicts 0.177 at 78.8 ms,
  // within 0.8 of the budget, and the next moving frames use it.
  const auto& l = RenderScaleController::ladder();
  RenderScaleController c(100);
  Cost cost = [](double f, int) { return 60 + 600 * f; };
  c.seed(100000);
  ASSERT_DOUBLE_EQ(c.scale(), 0.125);
  c.observe(l.back() * l.back(), cost(l.back() * l.back(), 0));
  EXPECT_DOUBLE_EQ(c.scale(), 0.125);
  c.observe(1, cost(1, 0));
  EXPECT_DOUBLE_EQ(c.scale(), l[10]);
  Frames r = simulate(c, 20, cost);
  EXPECT_EQ(r.changes, 0);
  EXPECT_LE(r.ms.back(), 80);
}

TEST(RenderScale, TheFirstFrameOnlySeedsTheFirstScale) {
  RenderScaleController c(100);
  c.seed(6000);                        // the first frame also compiled every pipeline
  EXPECT_DOUBLE_EQ(c.scale(), 0.125);  // 6000 / 64 = 94 ms
  EXPECT_DOUBLE_EQ(c.predicted_ms(1), 6000);
  // What that frame then took: 1400 ms per full frame, so up to 0.210 (62
  // ms, within 0.8 of the budget; 0.25 would be 87.5).
  c.observe(1.0 / 64, 1400.0 / 64);
  const double up = RenderScaleController::ladder()[9];
  EXPECT_DOUBLE_EQ(c.scale(), up);
  c.seed(6000);  // after an observed frame, a seed changes nothing
  EXPECT_DOUBLE_EQ(c.scale(), up);
  EXPECT_DOUBLE_EQ(c.predicted_ms(1), 1400);
}

TEST(RenderScale, NoiseAtAThresholdDoesNotMakeItOscillate) {
  // The true cost puts scale 0.5 at 95% of the budget; every other frame is
  // 10% slower or faster (the machine is shared). Picking the largest scale
  // that fits the last estimate alone would switch every frame; the median
  // and the raise margin change it once.
  RenderScaleController c(100);
  c.observe(1, 380);  // 0.5² × 380 = 95 ms
  ASSERT_DOUBLE_EQ(c.scale(), 0.5);
  Frames r = simulate(c, 100, [](double f, int i) { return 380 * f * (i % 2 == 0 ? 1.1 : 0.9); });
  EXPECT_LE(r.changes, 1);
  for (size_t i = 10; i < r.ms.size(); ++i) EXPECT_LE(r.ms[i], 100 * 1.1) << "frame " << i;
}

TEST(RenderScale, FollowsACostChangeWithinTwoFramesBothWays) {
  const auto& l = RenderScaleController::ladder();
  RenderScaleController c(100);
  // 360 ms full frames for 20 frames (scale 0.5 takes 90 ms), then 1440 ms
  // (0.25 takes 90), then 360 again.
  Frames r = simulate(c, 60, [](double f, int i) { return (i >= 20 && i < 40 ? 1440 : 360) * f; });
  EXPECT_DOUBLE_EQ(r.scales[19], 0.5);
  EXPECT_DOUBLE_EQ(r.scales[22], 0.25);  // two new estimates out of three move the median
  EXPECT_DOUBLE_EQ(r.scales[39], 0.25);
  // Back up to the largest scale predicted within kRaiseBelow of the budget:
  // 0.420 (64 ms), not 0.5 (90 ms), which it came down from.
  EXPECT_DOUBLE_EQ(r.scales[42], l[5]);
  EXPECT_DOUBLE_EQ(r.scales.back(), l[5]);
  for (size_t i = 0; i < r.ms.size(); ++i) {
    if (i == 0 || i == 20 || i == 21) continue;  // the frames that measured a change
    EXPECT_LE(r.ms[i], 100) << "frame " << i;
  }
}

TEST(RenderScale, ClampsAtAnEighthWhenNothingFits) {
  RenderScaleController c(10);
  Frames r = simulate(c, 10, [](double f, int) { return 20000 * f; });
  EXPECT_DOUBLE_EQ(r.scales.back(), 0.125);
}

TEST(RenderScale, ABudgetChangeTakesEffectAtTheNextFrameAndZeroMeansFullResolution) {
  const auto& l = RenderScaleController::ladder();
  RenderScaleController c(100);
  Cost cost = [](double f, int) { return 1440 * f; };
  simulate(c, 5, cost);
  EXPECT_DOUBLE_EQ(c.scale(), 0.25);
  c.set_budget_ms(400);  // 0.420 predicted 255 ms, within 0.8 × 400; 0.5 (360) is not
  simulate(c, 1, cost);
  EXPECT_DOUBLE_EQ(c.scale(), l[5]);
  c.set_budget_ms(0);
  simulate(c, 1, cost);
  EXPECT_EQ(c.scale(), 1.0);
}

TEST(RenderScale, ScaledSizeRoundsEachSideAndKeepsAPixel) {
  ScaledSize h = scaled_size(800, 450, 0.5);
  EXPECT_EQ(h.width, 400u);
  EXPECT_EQ(h.height, 225u);
  ScaledSize e = scaled_size(800, 450, 0.125);
  EXPECT_EQ(e.width, 100u);
  EXPECT_EQ(e.height, 56u);
  ScaledSize one = scaled_size(3, 2, 0.125);
  EXPECT_EQ(one.width, 1u);
  EXPECT_EQ(one.height, 1u);
  ScaledSize full = scaled_size(801, 451, 1.0);
  EXPECT_EQ(full.width, 801u);
  EXPECT_EQ(full.height, 451u);
}

}  // namespace
}  // namespace shafts
