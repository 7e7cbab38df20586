// Paper §5 (step 5, eq. 7): the shafts of light against independent
// references. The slicing (bound, polygons) on the CPU against exact
// heightmap shadow tests; every method on the GPU against the closed form of
// the analytic wall case (engine/reference/shaft_reference.h); the slice methods against
// the converged fp32 ray march; the ray march against itself at twice the
// steps; degenerate suns; the graph without occluders.
#include "passes/shafts.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>
#include <tuple>

#include "engine/frame/renderer.h"
#include "engine/reference/cloud_reference.h"
#include "engine/reference/shaft_reference.h"
#include "engine/scene/scene.h"
#include "engine/scene/shadow_fit.h"
#include "engine/vk/record.h"
#include "tests/gpu_fixture.h"
#include "tests/intermediates.h"
#include "tests/sample_scenes.h"

namespace shafts {
namespace {

using test::GpuTest;
using test::intermediate;
constexpr double kDeg = std::numbers::pi / 180.0;

using test::sample_scene;
using test::small;

// The world-space rays through pixel centres, as the GPU builds them.
struct PixelRays {
  explicit PixelRays(const FrameSpec& s)
      : inv(glm::dmat4(make_uniforms(s).inv_view_proj)), w(s.width), h(s.height) {}
  glm::dvec3 operator()(double x, double y) const {
    glm::dvec4 p = inv * glm::dvec4(2.0 * (x + 0.5) / w - 1.0, 2.0 * (y + 0.5) / h - 1.0, 0.5, 1.0);
    return glm::normalize(glm::dvec3(p) / p.w);
  }
  glm::dmat4 inv;
  double w, h;
};

// Relative RMSE of a against b over the RGB channels: sqrt(sum (a-b)^2 / sum b^2).
double relative_rmse(const std::vector<float>& a, const std::vector<float>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (i % 4 == 3) continue;
    num += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    den += double(b[i]) * b[i];
  }
  return std::sqrt(num / std::max(den, 1e-300));
}

// What the shafts took out of each pixel: unshadowed - shadowed (RGB per pixel).
std::vector<double> missing(const RenderResult& unshadowed, const RenderResult& shadowed) {
  std::vector<double> m;
  for (size_t i = 0; i < unshadowed.hdr.rgba.size(); ++i)
    if (i % 4 != 3) m.push_back(double(unshadowed.hdr.rgba[i]) - shadowed.hdr.rgba[i]);
  return m;
}

// Relative L1 error of the missing in-scattering: sum |a - ref| / sum |ref|.
double relative_l1(const std::vector<double>& a, const std::vector<double>& ref) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num += std::abs(a[i] - ref[i]);
    den += std::abs(ref[i]);
  }
  return num / std::max(den, 1e-300);
}

void expect_finite_non_negative(const RenderResult& r, const std::string& what) {
  for (float v : r.hdr.rgba) {
    ASSERT_TRUE(std::isfinite(v)) << what;
    ASSERT_GE(v, 0.f) << what;
  }
}

// --- The analytic case: a wall's shadow in a constant-density medium ----------

FrameSpec wall_spec(const WallSceneParams& w, uint32_t width, uint32_t height) {
  FrameSpec s = spec_from_scene(std::make_shared<const Scene>(make_wall_scene(w)));
  s.width = width;
  s.height = height;
  return s;
}

struct WallComparison {
  std::vector<double> gpu, closed_form;  // missing in-scattering, RGB per pixel
  double l1 = 0, bias = 0;               // relative L1 error, relative error of the total
  int shadowed_pixels = 0;
};

// The GPU's missing in-scattering (unshadowed minus the method's image)
// against the closed form through each pixel centre.
WallComparison compare_wall(const WallSceneParams& w, const FrameSpec& s, const RenderResult& base,
                            const RenderResult& res) {
  PixelRays ray(s);
  WallComparison e;
  e.gpu = missing(base, res);
  for (uint32_t y = 0; y < s.height; ++y)
    for (uint32_t x = 0; x < s.width; ++x) {
      glm::dvec3 m =
          wall_missing_inscatter(w, s.atmosphere, s.camera.position, ray(x, y), s.sun_direction);
      for (int c = 0; c < 3; ++c) e.closed_form.push_back(m[c]);
      if (m.b > 0) ++e.shadowed_pixels;
    }
  e.l1 = relative_l1(e.gpu, e.closed_form);
  double sg = 0, sc = 0;
  for (size_t i = 0; i < e.gpu.size(); ++i) {
    sg += e.gpu[i];
    sc += e.closed_form[i];
  }
  e.bias = sg / sc - 1.0;
  return e;
}

// The froxel grid at its default depth (32): measured relative L1 0.0547,
// bias of the total +0.037, mostly the leak under the floor of its 8-pixel
// cells (passes/froxel.cpp has the numbers); the bound leaves room above it.
constexpr double kFroxelWallL1 = 0.07;
// Epipolar sampling at its default 128 samples: measured relative L1 0.0221,
// bias of the total +0.0160 (at 256 samples 0.0181, +0.0109; the 512-step
// ray march 0.0062, +0.0062): the interpolation between marched samples
// across the wall's shadow edge and its 64-step marches (passes/epipolar.cpp);
// the bound leaves room above it.
constexpr double kEpipolarWallL1 = 0.03;

class ShaftAnalytic : public GpuTest, public ::testing::WithParamInterface<ShaftMethod> {};

// The paper's fp16 blending in place (subtract_inplace) is left out: its
// error at 256 slices is dominated by fp16 rounding against the whole pixel
// (ShaftPrecisionOfTheFp16Paths below).
TEST_P(ShaftAnalytic, WallShadowMatchesTheClosedFormAt256Slices) {
  WallSceneParams w;
  FrameSpec s = wall_spec(w, 96, 72);
  s.shaft_slices = 256;
  Renderer r(validated());
  FrameSpec none = s;
  none.shaft_method = ShaftMethod::None;
  RenderResult base = r.render(none);
  s.shaft_method = GetParam();
  RenderResult res = r.render(s);
  WallComparison e = compare_wall(w, s, base, res);
  std::cout << shaft_method_name(s.shaft_method)
            << (s.shaft_method == ShaftMethod::RayMarch
                    ? " (" + std::to_string(s.shaft_reference_steps) + " steps)"
                : s.shaft_method == ShaftMethod::Froxel
                    ? " (depth " + std::to_string(s.froxel_depth) + ")"
                : s.shaft_method == ShaftMethod::Epipolar
                    ? " (" + std::to_string(s.epipolar_samples) + " samples)"
                    : " n = 256")
            << ": relative L1 error " << e.l1 << ", bias of the total " << e.bias << " over "
            << e.shadowed_pixels << " pixels crossing the shadow\n";
  EXPECT_GT(e.shadowed_pixels, int(s.width * s.height / 4));
  EXPECT_LE(e.l1, s.shaft_method == ShaftMethod::Froxel     ? kFroxelWallL1
                  : s.shaft_method == ShaftMethod::Epipolar ? kEpipolarWallL1
                                                            : 0.02);
  EXPECT_EQ(res.shaft_clamped_pixels, 0);
}

INSTANTIATE_TEST_SUITE_P(Methods, ShaftAnalytic,
                         ::testing::Values(ShaftMethod::Subtract, ShaftMethod::Subtract32,
                                           ShaftMethod::FullVolume, ShaftMethod::RayMarch,
                                           ShaftMethod::Froxel, ShaftMethod::Epipolar),
                         [](const auto& info) {
                           return std::string(shaft_method_name(info.param));
                         });

// --- Precision (passes/shafts_subtract.h) --------------------------------------

// fp16 rounding of x (normal range), to nearest even or toward zero.
double round_half(double x, bool toward_zero) {
  if (x == 0) return 0;
  const double ulp = std::ldexp(1.0, int(std::floor(std::log2(std::abs(x)))) - 10);
  const double q = x / ulp;
  return (toward_zero ? std::trunc(q) : std::nearbyint(q)) * ulp;
}

// `slices` full-screen draws of `value` blended (ADD or REVERSE_SUBTRACT)
// onto an image of `format` cleared to `start`; the blue channel read back.
double blend_slices(Device& d, VkFormat format, float start, float value, int slices, Blend blend) {
  Graph g("blend-precision");
  ImageHandle x = g.create_image({"x", format, ImageExtent::absolute(4, 4)});
  PassId p = g.add_pass("slices", PassType::Graphics);
  ClearValue clear;
  for (float& c : clear.color) c = start;
  x = g.write(p, x, Access::ColorAttachmentWrite, clear);
  g.set_record(p, [=](PassContext& ctx) {
    const std::string name =
        "precision|" + std::to_string(int(format)) + std::to_string(int(blend));
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& dev) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = "test_color.frag";  // (x * c.x, y * c.y, c.z, c.w)
      desc.push_constant_size = 16;
      desc.color_formats = {format};
      desc.blend = blend;
      return create_graphics_pipeline(dev, desc);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe.pipeline);
    float color[4] = {0.f, 0.f, value, 0.f};
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, 16, color);
    for (int i = 0; i < slices; ++i) vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  g.export_image(x, Access::TransferSrc);
  CompiledGraph c = *g.compile(4, 4, [&](VkFormat f) { return format_features(d, f); }).graph;
  ImagePool pool;
  PipelineCache pipelines;
  Buffer ubo = create_buffer(d, "ubo", 256, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
  prepare_images(d, g, c, pool, {});
  VkCommandBuffer cmd = begin_commands(d);
  record_graph(d, pipelines, ubo, g, c, pool, cmd);
  submit_and_wait(d, cmd);
  const Image& img = *pool.bound.at(x.id);
  std::vector<float> px =
      to_rgba32f(readback_image(d, img, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT),
                 img.format);
  vkDeviceWaitIdle(d.device);
  destroy_pool(d, pool);
  destroy_pipelines(d, pipelines);
  destroy_buffer(d, ubo);
  return px[2];
}

// Two worst cases of fp16 summing, blended by this device: 99.9% shielded off 100
// in 1000 equal slices, and 1024 equal slices summed from 0. The fp16 result
// must be one of the two IEEE roundings (identified and printed); fp32 must be
// exact to its own precision.
TEST_F(GpuTest, ShaftPrecisionOfFp16AndFp32Blending) {
  auto d = create_device(validated());
  struct Case {
    const char* what;
    float start, value;
    int slices;
    Blend blend;
    double exact;
  };
  for (const Case& k :
       {Case{"100 - 1000 x 0.0999", 100.f, 0.0999f, 1000, Blend::ReverseSubtract,
             100.0 - 1000 * double(0.0999f)},
        Case{"0 + 1024 x 100/1024", 0.f, 100.f / 1024, 1024, Blend::Additive, 100.0}}) {
    double fp16 =
        blend_slices(*d, VK_FORMAT_R16G16B16A16_SFLOAT, k.start, k.value, k.slices, k.blend);
    double fp32 =
        blend_slices(*d, VK_FORMAT_R32G32B32A32_SFLOAT, k.start, k.value, k.slices, k.blend);
    double sim[2];
    for (int tz = 0; tz < 2; ++tz) {
      double v = round_half(k.start, tz);
      for (int i = 0; i < k.slices; ++i)
        v = round_half(k.blend == Blend::Additive ? v + k.value : v - k.value, tz);
      sim[tz] = v;
    }
    std::cout << k.what << ": exact " << k.exact << ", fp16 blending " << fp16 << " ("
              << (fp16 / k.exact - 1) * 100 << "%), fp32 blending " << fp32 << " ("
              << (fp32 / k.exact - 1) * 100 << "%); fp16 simulated: to nearest " << sim[0]
              << ", toward zero " << sim[1] << "\n";
    EXPECT_TRUE(fp16 == sim[0] || fp16 == sim[1]) << "fp16 blending matches neither rounding";
    EXPECT_NEAR(fp32, k.exact, 2e-4 * std::abs(k.start + k.exact) + 1e-6);
  }
}

// The two fp16 paths against fp32 accumulation on the wall. Each one's only
// extra error is fp16 rounding, bounded per pixel by the slices whose sample
// is in the shadow (a bound any logic error would break):
// - subtract (the shielded sum blended from zero in RGBA16F): each add
//   rounds to at most one fp16 ulp of the pixel's whole shielded sum S, and
//   the final difference to one ulp of the result;
// - subtract_inplace (every slice blended into the pixel): each subtraction
//   rounds to at most one fp16 ulp of the unshadowed pixel.
// fp32 accumulation must be at least as close to the closed form as either,
// and the in-place path's error must be the larger at n = 256 (printed: it
// was 0.137 there against subtract's 0.005 on lavapipe).
TEST_F(GpuTest, ShaftPrecisionOfTheFp16PathsOnTheWall) {
  WallSceneParams w;
  FrameSpec s = wall_spec(w, 96, 72);
  Renderer r(validated());
  FrameSpec none = s;
  none.shaft_method = ShaftMethod::None;
  RenderResult base = r.render(none);
  const double pre = pre_exposure(s);
  // One fp16 ulp of a radiance, as stored (pre-exposed); 0 for 0.
  auto ulp = [pre](double radiance) {
    double v = std::abs(radiance) * pre;
    return v > 0 ? std::ldexp(1.0, int(std::floor(std::log2(v))) - 10) / pre : 0.0;
  };
  PixelRays ray(s);
  // The same samples in all three: subtract_inplace has no sum to blur, so
  // it samples the slabs' midpoints (passes/shafts.cpp).
  s.slice_offsets = SliceOffsets::Midpoint;
  for (uint32_t n : {16u, 64u, 256u}) {
    s.shaft_slices = n;
    s.shaft_method = ShaftMethod::Subtract;
    RenderResult r16 = r.render(s);
    s.shaft_method = ShaftMethod::SubtractInPlace;
    RenderResult rin = r.render(s);
    s.shaft_method = ShaftMethod::Subtract32;
    RenderResult r32 = r.render(s);
    WallComparison e16 = compare_wall(w, s, base, r16), ein = compare_wall(w, s, base, rin),
                   e32 = compare_wall(w, s, base, r32);
    ShaftSlicing sl = shaft_slicing(s);
    int over16 = 0, over_in = 0;
    double worst16 = 0;  // the largest |fp16 - fp32| over its bound
    for (uint32_t y = 0; y < s.height; ++y)
      for (uint32_t x = 0; x < s.width; ++x) {
        glm::dvec3 d = ray(x, y);
        auto end = wall_scene_hit(w, s.camera.position, d);
        auto iv = swept_box_interval(w.wall, s.sun_direction, s.camera.position, d, 0.0, *end);
        double frags = iv ? (iv->b - iv->a) * glm::dot(d, sl.normal) / sl.spacing + 2.0 : 0.0;
        for (int c = 0; c < 3; ++c) {
          size_t i = (size_t(y) * s.width + x) * 4 + c;
          const double b = base.hdr.rgba[i], v32 = r32.hdr.rgba[i];
          const double shielded = b - v32;  // S, the sum the slices remove
          const double bound16 = frags * ulp(shielded) + ulp(v32) + 1e-7;
          const double d16 = std::abs(double(r16.hdr.rgba[i]) - v32);
          worst16 = std::max(worst16, d16 / bound16);
          if (d16 > bound16) ++over16;
          if (std::abs(double(rin.hdr.rgba[i]) - v32) > frags * ulp(b) + 1e-7) ++over_in;
        }
      }
    std::cout << "wall n = " << n << ": relative L1 (bias) subtract, fp16 sum " << e16.l1 << " ("
              << e16.bias << "); subtract_inplace " << ein.l1 << " (" << ein.bias
              << "); subtract32 " << e32.l1 << " (" << e32.bias
              << "); subtract's largest |fp16 - fp32| is " << worst16 << " of its rounding bound\n";
    EXPECT_EQ(over16, 0) << "subtract differs from fp32 by more than its rounding can explain";
    EXPECT_EQ(over_in, 0) << "subtract_inplace differs from fp32 by more than its rounding can "
                             "explain";
    EXPECT_LE(e32.l1, std::min(e16.l1, ein.l1) + 1e-3);
    if (n == 256) {
      EXPECT_LT(e16.l1, ein.l1);
    }
  }
}

// --- Against the converged reference --------------------------------------------

// (bias of the total, relative L1) of a method's missing in-scattering
// against the reference's.
std::pair<double, double> against_reference(const RenderResult& base, const RenderResult& ref,
                                            const RenderResult& res) {
  std::vector<double> mr = missing(base, ref), mm = missing(base, res);
  double sr = 0, sm = 0;
  for (size_t i = 0; i < mr.size(); ++i) {
    sr += mr[i];
    sm += mm[i];
  }
  return {sm / sr - 1.0, relative_l1(mm, mr)};
}

TEST_F(GpuTest, ShaftReferenceConvergence) {
  Renderer r(validated());
  for (auto [name, w, h] : {std::tuple{"valley", 96u, 54u}, std::tuple{"cumulus", 64u, 36u}}) {
    FrameSpec s = small(sample_scene(name), w, h);
    s.shaft_method = ShaftMethod::RayMarch;
    ASSERT_EQ(s.shaft_reference_steps, 512u);
    RenderResult at = r.render(s);
    s.shaft_reference_steps = 1024;
    RenderResult twice = r.render(s);
    FrameSpec none = s;
    none.shaft_method = ShaftMethod::None;
    RenderResult base = r.render(none);
    double change = relative_rmse(at.hdr.rgba, twice.hdr.rgba);
    double shafts = relative_rmse(at.hdr.rgba, base.hdr.rgba);
    std::cout << name << ": ray march 512 -> 1024 steps changes the image by " << change * 100
              << "% relative RMSE (the shafts themselves change it by " << shafts * 100 << "%)\n";
    EXPECT_LT(change, 1e-3);
    EXPECT_GT(shafts, 20 * change) << "the reference must see shadows";
  }
}

// The paper's sampling (the slabs' midpoints) at both densities, and the
// default interleaved offsets at the real density. (Interleaved at the
// constant density reaches the constant density's floor by n = 64: 0.2496
// there, 0.2499 at n = 256.)
TEST_F(GpuTest, ShaftSubtractErrorFallsAsSlicesRise) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("valley"), 96, 54);
  FrameSpec none = s, ref = s;
  none.shaft_method = ShaftMethod::None;
  ref.shaft_method = ShaftMethod::RayMarch;
  RenderResult base = r.render(none), rr = r.render(ref);
  for (auto [density, offsets] : {std::pair{ShaftDensity::Constant, SliceOffsets::Midpoint},
                                  std::pair{ShaftDensity::Local, SliceOffsets::Midpoint},
                                  std::pair{ShaftDensity::Local, SliceOffsets::Interleaved}}) {
    double last = 1e300;
    for (uint32_t n : {16u, 64u, 256u}) {
      s.shaft_slices = n;
      s.shaft_density = density;
      s.slice_offsets = offsets;
      RenderResult res = r.render(s);
      auto [bias, l1] = against_reference(base, rr, res);
      std::cout << "valley subtract n = " << n << ", I_v at "
                << (density == ShaftDensity::Constant ? "constant" : "local") << " density, "
                << slice_offsets_name(offsets) << ": relative L1 of the missing in-scattering "
                << l1 << ", bias " << bias << " (coverage " << res.shaft_coverage << ", fill "
                << res.shaft_fill << ", clamped " << res.shaft_clamped_pixels << ")\n";
      EXPECT_LT(l1, last) << "n = " << n;
      last = l1;
    }
  }
}

// The g_view and density decisions (README), measured against the reference (printed) and
// checked where the physics says which way they must go.
TEST_F(GpuTest, ShaftDecisionsMeasuredAgainstTheReference) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("valley"), 96, 54);
  s.shaft_method = ShaftMethod::Subtract32;
  s.shaft_slices = 128;
  FrameSpec none = s, ref = s;
  none.shaft_method = ShaftMethod::None;
  ref.shaft_method = ShaftMethod::RayMarch;
  RenderResult base = r.render(none), rr = r.render(ref);
  auto run = [&](const char* what, FrameSpec q) {
    RenderResult res = r.render(q);
    auto e = against_reference(base, rr, res);
    std::cout << "valley subtract32 n = 128, " << what << ": bias " << e.first << ", relative L1 "
              << e.second << ", clamped " << res.shaft_clamped_pixels << "\n";
    return e;
  };
  s.shaft_density = ShaftDensity::Constant;  // the paper's, not the default
  auto paper = run("constant density (bound mean), with g_view", s);
  FrameSpec q = s;
  q.shaft_view_attenuation = false;
  auto no_view = run("constant density, without g_view", q);
  q = s;
  q.shaft_density_altitude = altitude_of(s.camera.position, s.atmosphere.ground_radius);
  auto camera = run("constant density at the camera's altitude", q);
  q = s;
  q.shaft_density = ShaftDensity::Local;
  auto local = run("local density with integrated g_view", q);
  q.shaft_view_attenuation = false;
  auto local_no_view = run("local density, without g_view", q);
  // Without g_view every shadow is subtracted as if it were at the camera:
  // always more than with it.
  EXPECT_GT(no_view.first, paper.first);
  EXPECT_GT(local_no_view.first, local.first);
  // With the real density I_v is the reference's integrand; only the slices'
  // sampling is left.
  EXPECT_LT(std::abs(local.first), 0.02);
  EXPECT_LT(local.second, std::min({paper.second, camera.second, no_view.second}));
}

// Every pixel the clamp touched has a channel at exactly zero; forcing an
// overshoot (I_v at the density 3 km below the ground) makes some.
TEST_F(GpuTest, ShaftClampedPixelsAreCounted) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("valley"), 96, 54);
  FrameSpec none = s;
  none.shaft_method = ShaftMethod::None;
  RenderResult base = r.render(none);
  s.shaft_density = ShaftDensity::Constant;
  s.shaft_density_altitude = -3000.0;
  for (ShaftMethod m :
       {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::SubtractInPlace}) {
    s.shaft_method = m;
    RenderResult res = r.render(s);
    int64_t zeros = 0;
    for (size_t p = 0; p < size_t(s.width) * s.height; ++p) {
      bool zero = false;
      for (int c = 0; c < 3; ++c)
        if (res.hdr.rgba[p * 4 + c] == 0.f && base.hdr.rgba[p * 4 + c] > 0.f) zero = true;
      zeros += zero;
    }
    std::cout << shaft_method_name(m)
              << " with an overshooting density: " << res.shaft_clamped_pixels
              << " pixels clamped\n";
    EXPECT_GT(res.shaft_clamped_pixels, 0);
    EXPECT_EQ(res.shaft_clamped_pixels, zeros);
  }
}

TEST_F(GpuTest, ShaftCloudShadowsMatchTheReference) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("cumulus"), 64, 36);
  s.shaft_density = ShaftDensity::Local;  // leave the slices and G_p as the only approximations
  s.shaft_method = ShaftMethod::Subtract32;
  FrameSpec none = s, ref = s;
  none.shaft_method = ShaftMethod::None;
  ref.shaft_method = ShaftMethod::RayMarch;
  RenderResult base = r.render(none), rr = r.render(ref), res = r.render(s);
  auto [bias, l1] = against_reference(base, rr, res);
  // Rays that climb steeply leave the terrain's shadows behind at once and
  // see only cloud shadows.
  double cloud_missing_ref = 0, cloud_missing = 0;
  PixelRays ray(s);
  for (uint32_t y = 0; y < s.height; ++y)
    for (uint32_t x = 0; x < s.width; ++x) {
      if (ray(x, y).y < 0.2) continue;  // keep to rays that climb away from the terrain
      size_t i = (size_t(y) * s.width + x) * 4 + 2;
      cloud_missing_ref += base.hdr.rgba[i] - rr.hdr.rgba[i];
      cloud_missing += base.hdr.rgba[i] - res.hdr.rgba[i];
    }
  std::cout << "cumulus subtract32, local density: bias " << bias << ", relative L1 " << l1
            << "; cloud shadows on climbing rays: " << cloud_missing << " against the reference's "
            << cloud_missing_ref << "\n";
  EXPECT_GT(cloud_missing_ref, 0.0);
  EXPECT_NEAR(cloud_missing, cloud_missing_ref, 0.15 * cloud_missing_ref);
  EXPECT_LT(l1, 0.1);
}

// --- The clouds' view transmittance (glsl/cloud_view_moments.glsl) -------------

// The cumulus scene with its cloud made `k` times denser.
std::shared_ptr<const Scene> denser_clouds(const char* name, double k) {
  auto scene = std::make_shared<Scene>(*sample_scene(name));
  for (float& d : scene->clouds->density) d = float(d * k);
  scene->clouds->density_scale *= k;
  return scene;
}

// Pixels whose view ray the cloud hides (CPU reference transmittance through
// the whole box below `below`).
std::vector<bool> hidden_by_cloud(const FrameSpec& s, double below) {
  const CloudMedium medium = cloud_medium(*s.scene->clouds);
  CloudLight light;
  light.atmosphere = s.atmosphere;
  light.sun_direction = glm::normalize(s.sun_direction);
  PixelRays ray(s);
  std::vector<bool> out(size_t(s.width) * s.height);
  for (uint32_t y = 0; y < s.height; ++y)
    for (uint32_t x = 0; x < s.width; ++x)
      out[size_t(y) * s.width + x] =
          cloud_reference_ray(medium, light, s.camera.position, ray(x, y)).transmittance < below;
  return out;
}

// The shafts run after the clouds are composited: behind a cloud the
// in-scattering they take out reached the eye only through the cloud's view
// transmittance. An opaque cloud (cumulus x20) hides the terrain's shadows
// behind it; the slice methods must not subtract them there (before the view
// moments they did: the missing in-scattering on the hidden pixels was several
// times the reference's, and pixels were clamped at zero).
TEST_F(GpuTest, ShaftOpaqueCloudHidesTheShadowsBehindIt) {
  Renderer r(validated());
  FrameSpec s = small(denser_clouds("cumulus", 20.0), 96, 54);
  s.shaft_slices = 83;
  // The real density in I_v: with the paper's constant density some sky
  // pixels away from the cloud are over-subtracted and clamped on their own
  // (README: I_v's density; measured: 60 here, none hidden by the cloud).
  s.shaft_density = ShaftDensity::Local;
  FrameSpec none = s, ref = s;
  none.shaft_method = ShaftMethod::None;
  ref.shaft_method = ShaftMethod::RayMarch;
  RenderResult base = r.render(none), rr = r.render(ref);
  const std::vector<bool> hidden = hidden_by_cloud(s, 0.01);
  const size_t n_hidden = size_t(std::count(hidden.begin(), hidden.end(), true));
  ASSERT_GT(n_hidden, size_t(s.width) * s.height / 50) << "the cloud must cover the view";
  const std::vector<double> mr = missing(base, rr);
  for (ShaftMethod m : {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::FullVolume,
                        ShaftMethod::Froxel, ShaftMethod::Epipolar}) {
    s.shaft_method = m;
    RenderResult res = r.render(s);
    const std::vector<double> mm = missing(base, res);
    // On the hidden pixels: |missing - reference| summed, against the
    // reference's missing summed over every pixel (the hidden pixels' own
    // reference is near zero: the cloud hides what is behind it).
    double err = 0, total = 0;
    for (size_t i = 0; i < mr.size(); ++i) {
      total += std::abs(mr[i]);
      if (hidden[i / 3]) err += std::abs(mm[i] - mr[i]);
    }
    std::cout << "cumulus x20, " << shaft_method_name(m) << " n = 83: " << n_hidden
              << " hidden pixels, their |missing - reference| " << err / total
              << " of the reference's total; clamped " << res.shaft_clamped_pixels << "\n";
    // Measured with the smooth cumulus field (lavapipe): 0.0026 / 0.0010 /
    // 0.0076 / 0.0121 (subtract / subtract32 / fullvolume / froxel). With
    // the optical-depth moments and the slice hull that lost corners
    // (passes/shaft_slicing.cpp, convex_hull) it was 0.0197 / 0.0183 /
    // 0.0102 / 0.0121; the opacity-weighted moments alone gave 0.0168 /
    // 0.0150, the hull fix alone 0.0065 / 0.0054. Before, with the
    // thresholded field: 0.0096 / 0.0104 / 0.0105 / 0.0122. Without the
    // clouds' view transmittance fullvolume was 0.020 and the subtract
    // methods (constant density) 0.14 with 131-132 pixels clamped.
    // The froxels, which take the cloud's extinction into their cells: 0.0122;
    // epipolar sampling (the same in its marches): 0.00386 (thresholded field).
    EXPECT_LT(err / total, 0.015) << shaft_method_name(m);
    EXPECT_EQ(res.shaft_clamped_pixels, 0) << shaft_method_name(m);
  }
}

// The measurement that found the halo: cumulus at 320x180, n = 83, against the 512-step
// ray march, at the defaults (I_v at the real density, interleaved slabs).
// Measured (lavapipe, 2026-12-18, the smooth cumulus): relative RMSE 0.0040
// / 0.0024 / 0.0094 / 0.0106 / 0.0048 (subtract / subtract32 / fullvolume /
// froxel / epipolar), none clamped. With the paper's constant density, before
// the clouds' view transmittance: clamped 1009 / 978 / 0, relative RMSE
// 0.168 / 0.163 / 0.0225 (subtract / subtract32 / fullvolume); after it: 451 /
// 440 / 0, 0.121 / 0.115 / 0.0148, the pixels still clamped not behind the
// cloud (ShaftOpaqueCloudHidesTheShadowsBehindIt) but the constant density's.
TEST_F(GpuTest, ShaftCloudsCumulus320x180AgainstTheReference) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("cumulus"), 320, 180);
  s.shaft_slices = 83;
  FrameSpec none = s, ref = s;
  none.shaft_method = ShaftMethod::None;
  ref.shaft_method = ShaftMethod::RayMarch;
  RenderResult base = r.render(none), rr = r.render(ref);
  for (ShaftMethod m : {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::FullVolume,
                        ShaftMethod::Froxel, ShaftMethod::Epipolar}) {
    s.shaft_method = m;
    RenderResult res = r.render(s);
    auto [bias, l1] = against_reference(base, rr, res);
    std::cout << "cumulus 320x180 " << shaft_method_name(m) << " n = 83: clamped "
              << res.shaft_clamped_pixels << ", relative RMSE "
              << relative_rmse(res.hdr.rgba, rr.hdr.rgba) << ", missing in-scattering: relative L1 "
              << l1 << ", bias " << bias << "\n";
    const double rmse = relative_rmse(res.hdr.rgba, rr.hdr.rgba);
    // Every method within 0.016 (1.5 times the largest, the froxels'), none
    // clamped: the 0.14 and 600 clamped pixels the subtract methods were
    // allowed were the constant density's, no longer the default.
    EXPECT_LT(rmse, 0.016) << shaft_method_name(m);
    EXPECT_EQ(res.shaft_clamped_pixels, 0) << shaft_method_name(m);
  }
}

// --- Reduced-resolution shafts (FrameSpec::shaft_scale) ---------------------------

// Only the subtract methods take a scale below 1; the others are refused
// before anything is drawn (shaft_scale_problem).
TEST(ShaftScale, BelowOneOnlyForTheSubtractMethods) {
  FrameSpec s = small(sample_scene("valley"), 32, 18);
  for (ShaftMethod m : kShaftMethods) {
    s.shaft_method = m;
    s.shaft_scale = 0.5;
    bool takes =
        m == ShaftMethod::Subtract || m == ShaftMethod::Subtract32 || m == ShaftMethod::None;
    EXPECT_EQ(frame_spec_problem(s).empty(), takes) << shaft_method_name(m);
    s.shaft_scale = 1.0;
    EXPECT_EQ(frame_spec_problem(s), "") << shaft_method_name(m);
  }
  s.shaft_method = ShaftMethod::Subtract;
  for (double bad : {0.0, kMinShaftScale / 2, 1.5, std::nan("")}) {
    s.shaft_scale = bad;
    EXPECT_NE(frame_spec_problem(s), "") << bad;
  }
}

// Half-resolution slices on valley (192x108, subtract, n = 54) against the
// converged reference and against the full-resolution slices, overall and
// along the mountains' silhouettes. There a reduced texel covers terrain and
// sky; its slices run to the sky's (farther) end and sum the shadows behind
// the mountain, which a depth-blind upsample smears onto the terrain beside
// it. The same reduced sum upsampled bilinearly on the CPU shows how much.
// Measured (lavapipe, 2026-12-17), relative L1 of the missing in-scattering
// against the reference: 0.068 at full scale, 0.078 at half (bias -0.002 /
// +0.009). Along the silhouettes, on the terrain side, against the full
// scale: relative L1 0.147 depth-aware, 0.159 depth-blind; bias +0.039
// depth-aware, +0.095 depth-blind (the sky's sums bleeding onto the terrain;
// +0.275 with the depth weights but without taking off the part of a texel's
// sum beyond a pixel's end). The bounds leave a little room above those.
constexpr double kHalfScaleL1Bound = 0.09, kHalfScaleBiasBound = 0.02,
                 kHalfScaleSilhouetteL1Bound = 0.16, kHalfScaleSilhouetteBiasBound = 0.05;

TEST_F(GpuTest, ShaftHalfScaleAgainstTheReferenceAndAlongSilhouettes) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("valley"), 192, 108);
  s.shaft_method = ShaftMethod::Subtract;
  s.shaft_slices = 54;
  FrameSpec none = s, ref = s;
  none.shaft_method = ShaftMethod::None;
  ref.shaft_method = ShaftMethod::RayMarch;
  RenderResult base = r.render(none), rr = r.render(ref);
  RecordOptions keep;
  keep.read_back_intermediates = true;
  RenderResult full = r.render(s, keep);
  FrameSpec half_spec = s;
  half_spec.shaft_scale = 0.5;
  RenderResult half = r.render(half_spec, keep);
  auto [bias_full, l1_full] = against_reference(base, rr, full);
  auto [bias_half, l1_half] = against_reference(base, rr, half);
  std::cout << "valley 192x108 subtract n = 54 against the reference: relative L1 " << l1_full
            << " (bias " << bias_full << ") at full scale, " << l1_half << " (bias " << bias_half
            << ") at half scale; clamped " << full.shaft_clamped_pixels << " / "
            << half.shaft_clamped_pixels << "\n";
  EXPECT_LE(l1_half, kHalfScaleL1Bound);
  EXPECT_LE(std::abs(bias_half), kHalfScaleBiasBound);
  EXPECT_EQ(half.shaft_clamped_pixels, 0);

  // The silhouette band: pixels within 2 of one whose ray ends elsewhere
  // (terrain beside sky, g of the full-resolution ray ends).
  const IntermediateImage& end = intermediate(full, "shafts_ray_end");
  const IntermediateImage& sum = intermediate(half, "shafts_shielded_reduced");
  ASSERT_EQ(end.width, s.width);
  ASSERT_EQ(sum.width, s.width / 2);
  ASSERT_EQ(sum.height, s.height / 2);
  const int w = int(s.width), h = int(s.height), rw = int(sum.width), rh = int(sum.height);
  auto terrain = [&](int x, int y) { return end.rgba[4 * (size_t(y) * w + x) + 1] > 0.5f; };
  std::vector<bool> band(size_t(w) * h, false);
  int band_pixels = 0, band_terrain = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          int u = x + dx, v = y + dy;
          if (u >= 0 && v >= 0 && u < w && v < h && terrain(u, v) != terrain(x, y))
            band[size_t(y) * w + x] = true;
        }
      if (band[size_t(y) * w + x]) {
        ++band_pixels;
        band_terrain += terrain(x, y);
      }
    }
  ASSERT_GT(band_terrain, w / 2) << "valley's mountains must meet the sky in the view";
  // The same reduced sum upsampled bilinearly, blind to depth (the upsample's
  // taps and weights without the depth term), in hdr's units.
  const double unexpose = 1.0 / double(make_uniforms(half_spec).pre_exposure);
  std::vector<double> blind;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double ux = (x + 0.5) * rw / w - 0.5, uy = (y + 0.5) * rh / h - 0.5;
      int x0 = int(std::floor(ux)), y0 = int(std::floor(uy));
      double fx = ux - x0, fy = uy - y0;
      for (int c = 0; c < 3; ++c) {
        double v = 0;
        for (int j = 0; j < 2; ++j)
          for (int i = 0; i < 2; ++i) {
            int qx = std::clamp(x0 + i, 0, rw - 1), qy = std::clamp(y0 + j, 0, rh - 1);
            v += (i ? fx : 1 - fx) * (j ? fy : 1 - fy) * sum.rgba[4 * (size_t(qy) * rw + qx) + c];
          }
        blind.push_back(v * unexpose);
      }
    }
  // Relative L1 against the full-resolution slices' missing in-scattering,
  // over the band's terrain pixels (where the sky's sum would bleed) and
  // over every pixel.
  std::vector<double> m_full = missing(base, full), m_half = missing(base, half);
  auto l1_over = [&](const std::vector<double>& a, bool band_only) {
    std::vector<double> pa, pf;
    for (int p = 0; p < w * h; ++p)
      if (!band_only || (band[p] && terrain(p % w, p / w)))
        for (int c = 0; c < 3; ++c) {
          pa.push_back(a[3 * p + c]);
          pf.push_back(m_full[3 * p + c]);
        }
    return relative_l1(pa, pf);
  };
  const double aware_band = l1_over(m_half, true), blind_band = l1_over(blind, true);
  // The signed error of the band's terrain pixels: what bleeds from the sky
  // behind the mountains darkens them.
  auto band_bias = [&](const std::vector<double>& a) {
    double sa = 0, sf = 0;
    for (int p = 0; p < w * h; ++p)
      if (band[p] && terrain(p % w, p / w))
        for (int c = 0; c < 3; ++c) {
          sa += a[3 * p + c];
          sf += m_full[3 * p + c];
        }
    return sa / sf - 1;
  };
  const double aware_bias = band_bias(m_half), blind_bias = band_bias(blind);
  std::cout << "half scale against full scale: relative L1 " << l1_over(m_half, false)
            << " over every pixel; over the " << band_terrain
            << " terrain pixels beside the silhouette " << aware_band << " depth-aware, "
            << blind_band << " depth-blind (bilinear), bias " << aware_bias << " / " << blind_bias
            << " (" << band_pixels << " pixels in the band)\n";
  EXPECT_LT(aware_band, blind_band);
  EXPECT_LT(aware_bias, 0.5 * blind_bias) << "the upsample bleeds across the silhouette";
  EXPECT_LE(aware_band, kHalfScaleSilhouetteL1Bound);
  EXPECT_LE(std::abs(aware_bias), kHalfScaleSilhouetteBiasBound);
}

// Measured (lavapipe, 2026-12-17), relative L1 of the missing in-scattering
// against the reference, midpoints / interleaved: n = 16 0.239 / 0.0371,
// n = 32 0.116 / 0.0268, n = 83 0.0430 / 0.0206; the interleaved biases
// within 0.0030 (the midpoints' -0.051 at n = 16). Along the silhouettes,
// n = 32: 0.088 depth-aware, 0.123 depth-blind, 0.178 unblurred, 0.137 with
// midpoints; before the blur's linear fit (a weighted mean) it was 0.178
// with a bias of +0.14, the one-sided mean taking in the shield's steep rise
// below the ridges. At 192 x 108 the interleaved n = 32 (0.044) does not
// quite reach the midpoints' n = 83 (0.043): the blur's 5 pixels are a
// larger part of the shafts' detail there.
constexpr double kInterleavedBiasBound = 0.005, kInterleaved32L1Bound = 0.03,
                 kInterleavedSilhouetteL1Bound = 0.1;

// Interleaved slab offsets with the depth-aware blur (passes/shafts_blur.h)
// against the slab midpoints, on valley (384x216, subtract, I_v at the real
// density) against the converged reference: at every n the interleaved
// slices are closer, and at n = 32 closer than the midpoints at the default
// n = 83 (what lets the bands go without more slices). The same inputs give
// the same bytes (no per-frame randomness). Along the mountains' silhouettes
// the blur takes nothing from across the edge: the same raw sum blurred on
// the CPU without the depth weights (same taps) is further from the
// reference on the terrain pixels beside the sky.
// Measured (lavapipe, 2026-12-17): see the constants.
TEST_F(GpuTest, ShaftInterleavedSlicesAgainstTheReferenceAndAlongSilhouettes) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("valley"), 384, 216);
  s.shaft_method = ShaftMethod::Subtract;
  ASSERT_EQ(s.shaft_density, ShaftDensity::Local);
  ASSERT_EQ(s.slice_offsets, SliceOffsets::Interleaved);
  FrameSpec none = s, ref = s;
  none.shaft_method = ShaftMethod::None;
  ref.shaft_method = ShaftMethod::RayMarch;
  RenderResult base = r.render(none), rr = r.render(ref);
  std::map<std::pair<uint32_t, bool>, double> l1;
  auto at = [&](uint32_t n, bool interleaved) { return l1[std::pair{n, interleaved}]; };
  for (uint32_t n : {16u, 32u, 83u})
    for (bool interleaved : {false, true}) {
      FrameSpec q = s;
      q.shaft_slices = n;
      q.slice_offsets = interleaved ? SliceOffsets::Interleaved : SliceOffsets::Midpoint;
      RenderResult res = r.render(q);
      auto [bias, e] = against_reference(base, rr, res);
      l1[std::pair{n, interleaved}] = e;
      std::cout << "valley 384x216 subtract n = " << n
                << (interleaved ? " interleaved" : " midpoints") << ": relative L1 " << e
                << ", bias " << bias << ", clamped " << res.shaft_clamped_pixels << "\n";
      EXPECT_EQ(res.shaft_clamped_pixels, 0) << n << " " << interleaved;
      if (interleaved) {
        EXPECT_LE(std::abs(bias), kInterleavedBiasBound) << n;
      }
    }
  for (uint32_t n : {16u, 32u, 83u}) EXPECT_LT(at(n, true), at(n, false)) << "n = " << n;
  EXPECT_LE(at(32, true), at(83, false)) << "n = 32 interleaved against n = 83 midpoints";
  EXPECT_LE(at(32, true), kInterleaved32L1Bound);

  s.shaft_slices = 32;
  RecordOptions keep;
  keep.read_back_intermediates = true;
  RenderResult a = r.render(s, keep), b = r.render(s);
  EXPECT_EQ(a.hdr.rgba, b.hdr.rgba) << "the same inputs must give the same bytes";

  const IntermediateImage& end = intermediate(a, "shafts_ray_end");
  const IntermediateImage& raw = intermediate(a, "shafts_shielded");
  const int w = int(s.width), h = int(s.height);
  ASSERT_EQ(int(raw.width), w);
  auto terrain = [&](int x, int y) { return end.rgba[4 * (size_t(y) * w + x) + 1] > 0.5f; };
  // The depth-blind blur: the same separable taps (1/2, 1, 1, 1, 1/2), no weights.
  auto blur = [&](const std::vector<float>& in, int dx, int dy) {
    std::vector<float> out(in.size());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 4; ++c) {
          double sum = 0, wsum = 0;
          for (int j = -2; j <= 2; ++j) {
            int u = x + j * dx, v = y + j * dy;
            if (u < 0 || v < 0 || u >= w || v >= h) continue;
            double k = std::abs(j) == 2 ? 0.5 : 1.0;
            sum += k * in[4 * (size_t(v) * w + u) + c];
            wsum += k;
          }
          out[4 * (size_t(y) * w + x) + c] = float(sum / wsum);
        }
    return out;
  };
  const std::vector<float> blind_sum = blur(blur(raw.rgba, 1, 0), 0, 1);
  const double unexpose = 1.0 / double(make_uniforms(s).pre_exposure);
  std::vector<double> m_ref = missing(base, rr), m_aware = missing(base, a), m_blind, m_raw;
  for (int p = 0; p < w * h; ++p)
    for (int c = 0; c < 3; ++c) {
      // hdr less the sum, clamped at zero as the resolve does
      double hdr = base.hdr.rgba[4 * size_t(p) + c];
      m_blind.push_back(hdr - std::max(hdr - blind_sum[4 * size_t(p) + c] * unexpose, 0.0));
      m_raw.push_back(hdr - std::max(hdr - raw.rgba[4 * size_t(p) + c] * unexpose, 0.0));
    }
  FrameSpec mid = s;
  mid.slice_offsets = SliceOffsets::Midpoint;
  std::vector<double> m_mid = missing(base, r.render(mid));
  std::vector<double> ra, rb, rf, r_raw, rm;
  int band_terrain = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!terrain(x, y)) continue;
      bool band = false;
      for (int d = -2; d <= 2; ++d)
        band = band || (x + d >= 0 && x + d < w && !terrain(x + d, y)) ||
               (y + d >= 0 && y + d < h && !terrain(x, y + d));
      if (!band) continue;
      ++band_terrain;
      for (int c = 0; c < 3; ++c) {
        size_t i = 3 * (size_t(y) * w + x) + c;
        ra.push_back(m_aware[i]);
        rb.push_back(m_blind[i]);
        rf.push_back(m_ref[i]);
        r_raw.push_back(m_raw[i]);
        rm.push_back(m_mid[i]);
      }
    }
  ASSERT_GT(band_terrain, w / 2) << "valley's mountains must meet the sky in the view";
  const double aware_band = relative_l1(ra, rf), blind_band = relative_l1(rb, rf);
  std::cout << "along the silhouettes (" << band_terrain
            << " terrain pixels beside the sky), relative L1 against the reference: " << aware_band
            << " depth-aware, " << blind_band << " depth-blind, " << relative_l1(r_raw, rf)
            << " unblurred, " << relative_l1(rm, rf) << " midpoints\n";
  EXPECT_LT(aware_band, blind_band) << "the blur bleeds across the silhouette";
  EXPECT_LE(aware_band, kInterleavedSilhouetteL1Bound);
}

// --- Degenerate suns, the graph -------------------------------------------------

TEST_F(GpuTest, ShaftSunExactlyBehindAndInFrontOfTheCamera) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("valley"), 64, 36);
  const glm::dvec3 f = s.camera.forward;
  for (glm::dvec3 sun : {f, -f})
    for (ShaftMethod m : {ShaftMethod::Subtract, ShaftMethod::Subtract32,
                          ShaftMethod::SubtractInPlace, ShaftMethod::FullVolume,
                          ShaftMethod::RayMarch, ShaftMethod::Froxel, ShaftMethod::Epipolar}) {
      FrameSpec q = s;
      q.sun_direction = sun;
      q.shaft_method = m;
      q.shaft_slices = 32;
      RenderResult res = r.render(q);
      std::string what = std::string(shaft_method_name(m)) +
                         (sun == f ? ", sun straight ahead" : ", sun straight behind");
      EXPECT_TRUE(res.shafts) << what;
      expect_finite_non_negative(res, what);
    }
}

// Epipolar sampling's three layouts of lines (glsl/epipolar.glsl): the sun on
// the screen (the lines radiate from it), off it to the side (they start at
// the border, half of them invalid) and behind the camera (they converge on
// the anti-sun point), each against the 512-step ray march of the same frame
// on valley at 160x90, with the shafts' whole effect (the same frame without
// them against the reference) to show each frame has shafts to get right.
TEST_F(GpuTest, ShaftEpipolarMatchesTheReferenceWithTheSunOnOffScreenAndBehind) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("valley"), 160, 90);
  // The sun turned about the vertical from the scene's (on screen, ahead).
  auto turned = [&](double deg) {
    const double a = deg * kDeg;
    const glm::dvec3 d = s.sun_direction;
    return glm::dvec3(std::cos(a) * d.x + std::sin(a) * d.z, d.y,
                      -std::sin(a) * d.x + std::cos(a) * d.z);
  };
  // Measured relative RMSE (against the shafts' effect): on screen 8.74e-5
  // (0.00394), off screen 0.00199 (0.0372), behind 0.00128 (0.00420); the
  // bounds are 1.5x those. Behind, the interpolation leaves the most: at
  // 512 / 2048 samples 0.00093 / 0.00064, where the 64-step ray march is
  // 0.00029 off.
  const std::tuple<const char*, double, double> cases[] = {
      {"on screen", 0, 0.00013}, {"off screen", 70, 0.003}, {"behind", 180, 0.0019}};
  for (const auto& [what, deg, bound] : cases) {
    FrameSpec q = s;
    q.sun_direction = turned(deg);
    FrameSpec ref = q, none = q;
    ref.shaft_method = ShaftMethod::RayMarch;
    none.shaft_method = ShaftMethod::None;
    q.shaft_method = ShaftMethod::Epipolar;
    RenderResult rr = r.render(ref), res = r.render(q), base = r.render(none);
    const double err = relative_rmse(res.hdr.rgba, rr.hdr.rgba);
    const double effect = relative_rmse(base.hdr.rgba, rr.hdr.rgba);
    std::cout << "epipolar, sun " << what << ": relative RMSE " << err << " (the shafts' effect "
              << effect << "), clamped " << res.shaft_clamped_pixels << "\n";
    expect_finite_non_negative(res, what);
    EXPECT_GT(effect, 3 * err) << what;
    EXPECT_LE(err, bound) << what;
  }
}

// A pixel none of its four samples matches in depth (glsl/epipolar_apply.comp)
// takes a sample from the 4 x 4 around it that matches, if one does: valley
// at 256x256 with 32 samples along each line has a pixel of sky on the
// ridge's silhouette, (130, 117), whose four samples all lie on the terrain
// about 11.7 km away; taking the one nearest its depth, it scaled that
// sample's missing in-scattering per metre by its own ray (clamped to the
// shadows' far end, 35 km, 3x as long) and was 0.398 of the reference's peak
// too dark, the flaw the 4096x4096 stability case showed at 128 samples
// (0.223). Measured with the wider search: max error 0.0794 (elsewhere: the
// interpolation along the lines at 32 samples; relative RMSE 0.00916, 0.0117
// before); the bound is 1.5x that. Against the 512-step ray march, the sun's
// disc left out as in the stability suite.
TEST_F(GpuTest, ShaftEpipolarPixelsNoNearSampleMatchesTakeAMatchingOneFartherOut) {
  Renderer r(validated());
  FrameSpec s = small(sample_scene("valley"), 256, 256);
  s.sun_disc = false;
  s.epipolar_samples = 32;
  FrameSpec ref = s;
  ref.shaft_method = ShaftMethod::RayMarch;
  s.shaft_method = ShaftMethod::Epipolar;
  RenderResult rr = r.render(ref), res = r.render(s);
  expect_finite_non_negative(res, "epipolar at 256x256, 32 samples");
  double peak = 0, worst = 0;
  size_t at = 0;
  for (size_t i = 0; i < rr.hdr.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    peak = std::max(peak, double(rr.hdr.rgba[i]));
    const double d = std::abs(double(res.hdr.rgba[i]) - rr.hdr.rgba[i]);
    if (d > worst) {
      worst = d;
      at = i / 4;
    }
  }
  ASSERT_GT(peak, 0);
  std::cout << "epipolar 256x256, 32 samples: max error " << worst / peak << " of the peak at ("
            << at % s.width << ", " << at / s.width << "), relative RMSE "
            << relative_rmse(res.hdr.rgba, rr.hdr.rgba) << "\n";
  EXPECT_LE(worst / peak, 0.12) << "at (" << at % s.width << ", " << at / s.width << ")";
}

// At valley's own 640x480 the epipolar method's images take over the bytes
// of the terrain's depth, which the sky and cloud passes last used as a
// read-only depth attachment: that attachment must store nothing, or its
// store is a write the hand-over does not wait on (synchronization
// validation: WRITE_AFTER_WRITE; engine/vk/pipelines.cpp). The validated
// renderer fails the test on any message.
TEST_F(GpuTest, ShaftEpipolarAtFullSizeIsSynchronizationClean) {
  Renderer r(validated());
  FrameSpec s = spec_from_scene(sample_scene("valley"));
  s.shaft_method = ShaftMethod::Epipolar;
  RenderResult res = r.render(s);
  EXPECT_TRUE(res.shafts);
  expect_finite_non_negative(res, "epipolar at 640x480");
}

TEST_F(GpuTest, ShaftPassOnlyWithAnOccluderAndTheImageIsOtherwiseUnchanged) {
  Renderer r(validated());
  FrameSpec sky = small(sample_scene("sky"), 48, 32);
  sky.shaft_method = ShaftMethod::None;
  RenderResult without = r.render(sky);
  for (ShaftMethod m : {ShaftMethod::Subtract, ShaftMethod::Subtract32,
                        ShaftMethod::SubtractInPlace, ShaftMethod::FullVolume,
                        ShaftMethod::RayMarch, ShaftMethod::Froxel, ShaftMethod::Epipolar}) {
    sky.shaft_method = m;
    RenderResult with = r.render(sky);
    EXPECT_FALSE(with.shafts);
    EXPECT_EQ(with.graph_text.find("shafts"), std::string::npos) << with.graph_text;
    EXPECT_EQ(with.hdr.rgba, without.hdr.rgba);
  }
  FrameSpec valley = small(sample_scene("valley"), 48, 32);
  const std::pair<ShaftMethod, std::vector<const char*>> passes[] = {
      {ShaftMethod::Subtract, {"shafts_ray_end", "shafts_subtract", "shafts_resolve"}},
      {ShaftMethod::Subtract32, {"shafts_ray_end", "shafts_subtract32", "shafts_resolve"}},
      {ShaftMethod::SubtractInPlace, {"shafts_ray_end", "shafts_subtract_inplace", "shafts_clamp"}},
      {ShaftMethod::FullVolume,
       {"shafts_ray_end", "shafts_fullvolume", "shafts_fullvolume_resolve"}},
      {ShaftMethod::RayMarch, {"shafts_ray_end", "shafts_raymarch"}},
      {ShaftMethod::Froxel,
       {"shafts_ray_end", "shafts_froxel_scatter", "shafts_froxel_integrate",
        "shafts_froxel_apply"}},
      {ShaftMethod::Epipolar,
       {"shafts_ray_end", "shafts_epipolar_coords", "shafts_epipolar_refine",
        "shafts_epipolar_march", "shafts_epipolar_interpolate", "shafts_epipolar_apply"}}};
  for (const auto& [m, names] : passes) {
    valley.shaft_method = m;
    std::string text = r.graph_text(valley);
    for (const char* n : names)
      EXPECT_NE(text.find(std::string(n) + " ("), std::string::npos) << n << "\n" << text;
  }
  valley.shaft_method = ShaftMethod::None;
  EXPECT_EQ(r.graph_text(valley).find("shafts"), std::string::npos);
}

// The subtract methods' cull mask (passes/shafts_cull.h) drops only slice
// fragments that would have discarded (lit, or behind the ray's end): the
// same bytes with and without it, for each subtract method, on terrain
// (valley, noon) and with clouds over terrain (cumulus). The mask is in the
// graph only for those methods at full scale, and on valley it rules out
// slabs in some tiles and keeps them in others (it is not all or nothing).
// Measured (lavapipe, 2026-12-17): 0.468 of the (tile, slab) pairs kept.
constexpr double kCullKeptBound = 0.55;
TEST_F(GpuTest, ShaftCullMaskLeavesTheImageUnchanged) {
  Renderer r(validated());
  for (const char* scene : {"valley", "noon", "cumulus"})
    for (ShaftMethod m :
         {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::SubtractInPlace}) {
      FrameSpec s = small(sample_scene(scene), 96, 54);
      s.shaft_method = m;
      s.shaft_cull = false;
      RenderResult off = r.render(s);
      s.shaft_cull = true;
      RecordOptions keep;
      keep.read_back_intermediates = true;
      RenderResult on = r.render(s, keep);
      const std::string what = std::string(scene) + " " + shaft_method_name(m);
      EXPECT_EQ(on.hdr.rgba, off.hdr.rgba) << what;
      EXPECT_EQ(off.graph_text.find("shafts_cull"), std::string::npos) << what;
      EXPECT_NE(on.graph_text.find("shafts_cull_mask ("), std::string::npos) << what;
      if (std::string(scene) == "valley" && m == ShaftMethod::Subtract) {
        // The slabs each tile keeps, against all of them: the mask rules out
        // most (tile, slab) pairs. Measured: 96x54, n = 83, see the print.
        const IntermediateImage& ranges = intermediate(on, "shafts_cull_ranges");
        double kept = 0, empty = 0, tiles = double(ranges.rgba.size() / 4);
        for (size_t i = 0; i < ranges.rgba.size(); i += 4) {
          const float first = ranges.rgba[i], last = ranges.rgba[i + 1];
          if (first > last)
            ++empty;
          else
            kept += last - first + 1;
        }
        const double fraction = kept / (tiles * s.shaft_slices);
        std::cout << "valley 96x54 n = " << s.shaft_slices << ": the cull ranges keep " << fraction
                  << " of the (tile, slab) pairs; " << empty << " of " << tiles
                  << " tiles keep none\n";
        EXPECT_LT(fraction, kCullKeptBound);
        EXPECT_GT(fraction, 0.0);
        // Per pixel, after the mask's own refinement (an upper bound on the
        // fragments that pass: the polygons taken as covering everything).
        const IntermediateImage& mask = intermediate(on, "shafts_cull_mask");
        double through = 0, pixels = 0;
        for (uint32_t y = 0; y < mask.height; ++y)
          for (uint32_t x = 0; x < mask.width; ++x) {
            const float d = mask.rgba[4 * (size_t(y) * mask.width + x)];
            const size_t t = (y / SHAFTS_CULL_TILE) * ranges.width + x / SHAFTS_CULL_TILE;
            if (d > 0 && std::floor(d * SHAFTS_CULL_DEPTH_SCALE) >= ranges.rgba[4 * t]) ++pixels;
            if (d > 0) through += std::floor(d * SHAFTS_CULL_DEPTH_SCALE) + 1 - ranges.rgba[4 * t];
          }
        std::cout << "  at most " << through << " slice fragments pass the mask, over " << pixels
                  << " of " << mask.width * mask.height << " pixels\n";
        EXPECT_LT(pixels, double(mask.width) * mask.height);
      }
    }
  FrameSpec s = small(sample_scene("valley"), 96, 54);
  for (ShaftMethod m : {ShaftMethod::FullVolume, ShaftMethod::RayMarch}) {
    s.shaft_method = m;
    EXPECT_EQ(r.graph_text(s).find("shafts_cull"), std::string::npos) << shaft_method_name(m);
  }
  s.shaft_method = ShaftMethod::Subtract;
  s.shaft_scale = 0.5;
  EXPECT_EQ(r.graph_text(s).find("shafts_cull"), std::string::npos);
}

// The baseline where its view volume is deep: the sun behind the camera (the
// sky beyond the terrain lies past the shadow map's far plane and must read
// lit), the camera at 8 km (sky rays that meet the ground sphere must end
// there), a flat homogeneous atmosphere (view rays 10000 km long).
TEST_F(GpuTest, ShaftFullVolumeInDeepViewVolumes) {
  Renderer r(validated());
  for (int k = 0; k < 3; ++k) {
    FrameSpec s = small(sample_scene("valley"), 64, 36);
    std::string what;
    if (k == 0) {
      what = "sun behind the camera";
      s.sun_direction = -glm::normalize(s.camera.forward);
      s.sun_direction.y = std::abs(s.sun_direction.y);
      s.sun_direction = glm::normalize(s.sun_direction);
    } else if (k == 1) {
      what = "camera at 8 km";
      s.camera.position.y = 8000;
    } else {
      what = "flat homogeneous atmosphere";
      s.atmosphere.ground_radius = 1e9;
      s.atmosphere.top_radius = 1e9 + 60000;
      s.atmosphere.rayleigh_scale_height = s.atmosphere.mie_scale_height = 1e9;
    }
    FrameSpec ref = s;
    ref.shaft_method = ShaftMethod::RayMarch;
    RenderResult rr = r.render(ref);
    s.shaft_method = ShaftMethod::FullVolume;
    RenderResult res = r.render(s);
    double e = relative_rmse(res.hdr.rgba, rr.hdr.rgba);
    std::cout << "fullvolume n = 83, " << what << ": relative RMSE " << e
              << " against the reference (view volume " << shaft_slicing(s).view_max / 1000
              << " km deep along the slice normal)\n";
    EXPECT_LT(e, 0.03) << what;
  }
}

// --- Timing (run by hand: --gtest_also_run_disabled_tests) ----------------------

struct TimeStats {
  double median = 0, min = 0, max = 0;
};
TimeStats time_stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return {n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), v.front(), v.back()};
}

// Per-method GPU time of the shafts passes (every pass named shafts_*, from
// the renderer's timestamps) at 640x480, median (min-max) over
// SHAFTS_TIMING_FRAMES frames (default 20; the ray march in every fourth
// round) after two warm-up frames each. The configurations are rendered
// interleaved, round by round, so that a change of machine load falls on all
// of them alike.
TEST_F(GpuTest, DISABLED_ShaftTimings) {
  const char* env = std::getenv("SHAFTS_TIMING_FRAMES");
  const int frames = env ? std::max(1, std::atoi(env)) : 20;
  Renderer r(DeviceOptions{});  // timings without the validation layer
  for (const char* name : {"valley", "cumulus"}) {
    FrameSpec s = small(sample_scene(name), 640, 480);
    struct Config {
      ShaftMethod m;
      uint32_t n;
      FrameSpec spec;
      std::vector<double> total;
      std::map<std::string, std::vector<double>> per_pass;
      RenderResult last;
    };
    std::vector<Config> configs;
    for (ShaftMethod m : {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::FullVolume})
      for (uint32_t n : {32u, 54u, 83u}) configs.push_back({m, n, s, {}, {}, {}});
    configs.push_back({ShaftMethod::RayMarch, 512, s, {}, {}, {}});
    for (Config& c : configs) {
      c.spec.shaft_method = c.m;
      if (c.m == ShaftMethod::RayMarch)
        c.spec.shaft_reference_steps = c.n;
      else
        c.spec.shaft_slices = c.n;
    }
    for (int round = -2; round < frames; ++round)
      for (Config& c : configs) {
        if (c.m == ShaftMethod::RayMarch && round >= 0 && round % 4 != 0) continue;
        c.last = r.render(c.spec);
        if (round < 0) continue;
        double sum = 0;
        for (const PassTime& p : c.last.pass_ms)
          if (p.pass.rfind("shafts_", 0) == 0) {
            sum += p.ms;
            c.per_pass[p.pass].push_back(p.ms);
          }
        c.total.push_back(sum);
      }
    for (const Config& c : configs) {
      TimeStats t = time_stats(c.total);
      std::cout << "| " << name << " | " << shaft_method_name(c.m) << " | " << c.n << " | "
                << t.median << " (" << t.min << "-" << t.max << ") | " << c.total.size() << " | "
                << c.last.shaft_coverage << " | " << c.last.shaft_fill << " | "
                << c.last.shaft_clamped_pixels << " |";
      for (auto& [pass, v] : c.per_pass) std::cout << " " << pass << " " << time_stats(v).median;
      std::cout << std::endl;
    }
  }
}

}  // namespace
}  // namespace shafts
