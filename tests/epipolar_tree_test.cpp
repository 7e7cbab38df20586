// The epipolar method's min/max trees (passes/epipolar.h,
// glsl/epipolar_tree.glsl): the block min/max map against a brute-force
// reduction of the shadow map, every tree node against its children, the
// share of march steps the trees decide, and the image against the plain
// march that tests the shadow map at every step.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <stdexcept>

#include "engine/frame/renderer.h"
#include "engine/vk/record.h"
#include "passes/epipolar.h"
#include "tests/gpu_fixture.h"
#include "tests/intermediates.h"
#include "tests/sample_scenes.h"

namespace shafts {
namespace {

using test::GpuTest;
using test::intermediate;
using test::sample_scene;
using test::small;

// The largest difference of the shafts' missing light between two renders of
// the same frame, relative to the largest the shafts take out (the frame
// without them against `a`).
double max_relative_difference(const RenderResult& none, const RenderResult& a,
                               const RenderResult& b) {
  double diff = 0, effect = 0;
  for (size_t i = 0; i < a.hdr.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    diff = std::max(diff, std::abs(double(a.hdr.rgba[i]) - b.hdr.rgba[i]));
    effect = std::max(effect, double(none.hdr.rgba[i]) - a.hdr.rgba[i]);
  }
  return diff / std::max(effect, 1e-30);
}

// Measured (lavapipe, 2026-12-18, valley 320x180, the sun on screen / behind
// the camera, 16-texel blocks): the trees decide 0.80 / 0.70 of the marches'
// steps (4-texel blocks 0.91 / 0.90, 8: 0.86 / 0.83); against the plain
// march no pixel differs (the same steps and weights; only the shadow test
// is taken from the tree, and where it decides the filter reads all 1 or
// all 0). The bounds: half the steps, 1e-4 of the largest shaft.
constexpr double kDecidedShareBound = 0.5;
constexpr double kTreeAgainstPlainBound = 1e-4;

TEST_F(GpuTest, EpipolarTreesAreConservativeAndMatchThePlainMarch) {
  for (double turn : {0.0, 180.0}) {
    Renderer r(validated());  // fresh: the block min/max map is written in this frame
    FrameSpec s = small(sample_scene("valley"), 320, 180);
    if (turn != 0) {
      const double a = turn * std::acos(-1.0) / 180;
      const glm::dvec3 d = s.sun_direction;
      s.sun_direction = glm::dvec3(std::cos(a) * d.x + std::sin(a) * d.z, d.y,
                                   -std::sin(a) * d.x + std::cos(a) * d.z);
    }
    s.shaft_method = ShaftMethod::Epipolar;
    s.epipolar_trees = true;
    RecordOptions keep;
    keep.read_back_intermediates = true;
    RenderResult with = r.render(s, keep);
    const std::string where = turn == 0 ? "sun on screen" : "sun behind";

    // The block min/max map: exactly the shadow map's min and max over each
    // kEpipolarTreeBlock^2 block.
    const IntermediateImage& map = intermediate(with, "shadow_map");
    const IntermediateImage& mm = intermediate(with, "shafts_epipolar_minmax");
    ASSERT_EQ(mm.width, (map.width + kEpipolarTreeBlock - 1) / kEpipolarTreeBlock);
    size_t wrong_blocks = 0;
    for (uint32_t by = 0; by < mm.height; ++by)
      for (uint32_t bx = 0; bx < mm.width; ++bx) {
        float lo = 1, hi = 0;
        for (uint32_t y = by * kEpipolarTreeBlock;
             y < std::min(map.height, (by + 1) * kEpipolarTreeBlock); ++y)
          for (uint32_t x = bx * kEpipolarTreeBlock;
               x < std::min(map.width, (bx + 1) * kEpipolarTreeBlock); ++x) {
            const float d = map.rgba[4 * (size_t(y) * map.width + x)];
            lo = std::min(lo, d);
            hi = std::max(hi, d);
          }
        const size_t i = 4 * (size_t(by) * mm.width + bx);
        wrong_blocks += mm.rgba[i] != lo || mm.rgba[i + 1] != hi;
      }
    EXPECT_EQ(wrong_blocks, 0u) << where;

    // The trees: each node's (min, max) that of its two children; the
    // entries themselves ordered and within the depth range.
    const IntermediateImage& tree = intermediate(with, "epipolar_tree");
    const uint32_t entries = (tree.height + 1) / 2;
    ASSERT_EQ(tree.width, kEpipolarLines);
    ASSERT_TRUE(entries >= 2 && (entries & (entries - 1)) == 0) << entries;
    auto node = [&](uint32_t line, uint32_t level, uint32_t n) {
      const uint32_t y = 2 * entries - ((2 * entries) >> level) + n;
      const size_t i = 4 * (size_t(y) * tree.width + line);
      return std::pair<float, float>(tree.rgba[i], tree.rgba[i + 1]);
    };
    size_t wrong_nodes = 0, bad_entries = 0;
    for (uint32_t l = 0; l < tree.width; ++l) {
      for (uint32_t k = 0; k < entries; ++k) {
        auto [lo, hi] = node(l, 0, k);
        bad_entries += !(lo >= 0 && lo <= hi && hi <= 1);
      }
      for (uint32_t level = 1; (entries >> level) >= 1; ++level)
        for (uint32_t n = 0; n < (entries >> level); ++n) {
          auto [lo, hi] = node(l, level, n);
          auto [a_lo, a_hi] = node(l, level - 1, 2 * n);
          auto [b_lo, b_hi] = node(l, level - 1, 2 * n + 1);
          wrong_nodes += lo != std::min(a_lo, b_lo) || hi != std::max(a_hi, b_hi);
        }
    }
    EXPECT_EQ(wrong_nodes, 0u) << where;
    EXPECT_EQ(bad_entries, 0u) << where;

    // The share of the marched samples' steps the trees decided (the march
    // writes the count in alpha; glsl/epipolar_march.comp).
    const IntermediateImage& coords = intermediate(with, "epipolar_coords");
    const IntermediateImage& march = intermediate(with, "epipolar_march_rayleigh");
    double decided = 0, marched = 0;
    for (size_t i = 0; i < coords.rgba.size(); i += 4)
      if (coords.rgba[i + 3] > 1.5) {
        marched += 1;
        decided += march.rgba[i + 3];
      }
    ASSERT_GT(marched, 0);
    const double share = decided / (marched * kEpipolarSteps);

    // The same frame with every step tested: the same image up to rounding.
    FrameSpec plain = s, none = s;
    plain.epipolar_trees = false;
    none.shaft_method = ShaftMethod::None;
    RenderResult without = r.render(plain, keep), base = r.render(none);
    const double diff = max_relative_difference(base, with, without);
    // And the marched samples themselves (fp32, before the interpolation and
    // the fp16 image), relative to the largest.
    double sample_diff = 0, sample_max = 0;
    for (const char* name : {"epipolar_march_rayleigh", "epipolar_march_mie"}) {
      const IntermediateImage &a = intermediate(with, name), &b = intermediate(without, name);
      ASSERT_EQ(a.rgba.size(), b.rgba.size());
      for (size_t i = 0; i < a.rgba.size(); ++i) {
        if (i % 4 == 3) continue;  // the decided steps' count
        sample_diff = std::max(sample_diff, std::abs(double(a.rgba[i]) - b.rgba[i]));
        sample_max = std::max(sample_max, std::abs(double(b.rgba[i])));
      }
    }
    sample_diff /= std::max(sample_max, 1e-30);
    std::cout << "epipolar trees, valley 320x180, " << where << ": " << entries
              << " entries per row, " << share << " of the steps decided; against the plain "
              << "march, largest difference " << diff << " of the largest shaft, " << sample_diff
              << " of the largest marched sample\n";
    EXPECT_GE(share, kDecidedShareBound) << where;
    EXPECT_LE(diff, kTreeAgainstPlainBound) << where;
    EXPECT_LE(sample_diff, kTreeAgainstPlainBound) << where;
    EXPECT_EQ(without.graph_text.find("shafts_epipolar_tree"), std::string::npos);
  }
}

}  // namespace
}  // namespace shafts
