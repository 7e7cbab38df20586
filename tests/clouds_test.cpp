// The clouds (paper §4.2, passes/clouds.h) on the GPU against the
// double-precision CPU ray march of the same model (engine/reference/cloud_reference.h):
// accuracy and its convergence in the slice count, the slicing's degenerate
// sun directions, exactness without cloud, stiffness with an opaque one, and
// the attenuation buffer's G_p as the shafts will read it.
#include "passes/clouds.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>

#include "engine/frame/renderer.h"
#include "engine/reference/cloud_reference.h"
#include "engine/vk/record.h"
#include "tests/cloud_scenes.h"
#include "tests/gpu_fixture.h"

namespace shafts {
namespace {

using test::GpuTest;
constexpr double kDeg = std::numbers::pi / 180.0;
using test::blob_volume;
using test::clouds_only;
using test::scene_with;
using test::spec_for;
using test::View;

// Pixel ray directions as the renderer's projection makes them.
glm::dvec3 pixel_dir(const FrameSpec& s, uint32_t x, uint32_t y) {
  glm::dmat4 inv(make_uniforms(s).inv_view_proj);
  glm::dvec4 p =
      inv * glm::dvec4(2.0 * (x + 0.5) / s.width - 1.0, 2.0 * (y + 0.5) / s.height - 1.0, 0.5, 1.0);
  return glm::normalize(glm::dvec3(p) / p.w);
}

struct Reference {
  std::vector<CloudRay> rays;  // per pixel
};

Reference reference_image(const FrameSpec& s, const CloudVolume& v, double steps_per_voxel = 4.0) {
  Reference r;
  CloudMedium m = cloud_medium(v, steps_per_voxel);
  CloudLight light;
  light.atmosphere = s.atmosphere;
  light.sun_direction = glm::normalize(s.sun_direction);
  light.ambient = s.cloud_ambient;
  r.rays.resize(size_t(s.width) * s.height);
  for (uint32_t y = 0; y < s.height; ++y)
    for (uint32_t x = 0; x < s.width; ++x)
      r.rays[size_t(y) * s.width + x] =
          cloud_reference_ray(m, light, s.camera.position, pixel_dir(s, x, y));
  return r;
}

struct Errors {
  double image = 0;  // RMS(gpu - ref) / RMS(ref) of the final image over the footprint
  double cloud = 0;  // the same for what the cloud changes, L - B
  size_t pixels = 0;
};

// The footprint: pixels whose reference ray loses at least 1% to the cloud.
Errors compare(const RenderResult& gpu, const RenderResult& cloud_free, const Reference& ref) {
  Errors e;
  double num = 0, den = 0, cnum = 0, cden = 0;
  for (size_t p = 0; p < ref.rays.size(); ++p) {
    const CloudRay& r = ref.rays[p];
    if (!(1.0 - r.transmittance > 0.01)) continue;
    ++e.pixels;
    for (int c = 0; c < 3; ++c) {
      const double b = cloud_free.hdr.rgba[p * 4 + c];
      const double expected = r.transmittance * b + r.radiance[c];
      const double got = gpu.hdr.rgba[p * 4 + c];
      num += (got - expected) * (got - expected);
      den += expected * expected;
      cnum += ((got - b) - (expected - b)) * ((got - b) - (expected - b));
      cden += (expected - b) * (expected - b);
    }
  }
  e.image = std::sqrt(num / den);
  e.cloud = std::sqrt(cnum / cden);
  return e;
}

void expect_finite_non_negative(const RenderResult& r, const std::string& what) {
  for (size_t i = 0; i < r.hdr.rgba.size(); ++i) {
    ASSERT_TRUE(std::isfinite(r.hdr.rgba[i])) << what << " value " << i;
    ASSERT_GE(r.hdr.rgba[i], 0.f) << what << " value " << i;
  }
}

class CloudAccuracy : public GpuTest, public ::testing::WithParamInterface<View> {};

// The slices converge to the ray-marched model: the error falls as the slice
// count rises, monotone within a noise margin of 0.001 (the floor that does
// not depend on the slices: 128^2 attenuation texels, per-vertex air terms,
// the fp16 offscreen buffer, lavapipe's filtering; measured 0.0005-0.0025),
// and at 256 slices the relative RMSE over the cloud's footprint is at most
// 5% (measured 0.05-0.25%).
TEST_P(CloudAccuracy, ErrorFallsWithTheSliceCountAndIsSmallAt256) {
  const View view = GetParam();
  const CloudVolume volume = blob_volume(1.0);
  auto cloudy = scene_with(volume);
  Renderer r(validated());
  RenderResult cloud_free = r.render(spec_for(view, scene_with(std::nullopt), 83));
  const Reference ref = reference_image(spec_for(view, cloudy, 83), volume);
  std::vector<double> errors;
  for (uint32_t n : {16u, 32u, 83u, 256u}) {
    FrameSpec s = spec_for(view, cloudy, n);
    RenderResult res = r.render(s);
    expect_finite_non_negative(res, view.name);
    Errors e = compare(res, cloud_free, ref);
    ASSERT_GT(e.pixels, 300u) << "the cloud should fill a good part of the view";
    std::cout << view.name
              << (cloud_slicing(s).back_to_front ? " (back to front)" : " (front to back)") << ": "
              << n << " slices: relative RMSE " << e.image << " of the image, " << e.cloud
              << " of the cloud's change, over " << e.pixels << " pixels\n";
    errors.push_back(e.image);
  }
  for (size_t i = 1; i < errors.size(); ++i)
    EXPECT_LE(errors[i], errors[i - 1] + 0.001) << "slice count step " << i;
  EXPECT_LE(errors.back(), 0.05);
  EXPECT_LT(errors.back(), errors.front()) << "more slices must help overall";
}

INSTANTIATE_TEST_SUITE_P(CloudSun, CloudAccuracy,
                         ::testing::Values(View{"sun_ahead", {0, 400, 0}, 25, 35},
                                           View{"sun_behind", {0, 400, 0}, 40, 150},
                                           View{"sun_exactly_ahead", {0, 400, 0}, 0, 0, +1},
                                           View{"sun_exactly_behind", {0, 3800, 0}, 0, 0, -1}),
                         [](const ::testing::TestParamInfo<View>& info) {
                           return std::string(info.param.name);
                         });

class CloudTest : public GpuTest {};

TEST_F(CloudTest, DensityScaleZeroGivesExactlyTheCloudFreeImage) {
  Renderer r(validated());
  // With terrain: the cumulus scene, its cloud at scale 0, against the same
  // scene without a cloud.
  Scene cumulus = load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/cumulus.gltf");
  Scene empty = cumulus;
  for (float& d : empty.clouds->density) d *= 0.f;
  empty.clouds->density_scale = 0.0;
  Scene none = cumulus;
  none.clouds.reset();
  auto spec = [](Scene s) {
    FrameSpec f = spec_from_scene(std::make_shared<const Scene>(std::move(s)));
    f.width = 80;
    f.height = 45;
    clouds_only(f);
    return f;
  };
  RenderResult with = r.render(spec(empty));
  RenderResult without = r.render(spec(none));
  EXPECT_NE(with.graph_text.find("cloud_slices"), std::string::npos) << with.graph_text;
  EXPECT_EQ(without.graph_text.find("cloud"), std::string::npos) << without.graph_text;
  EXPECT_EQ(with.hdr.rgba, without.hdr.rgba);
  EXPECT_EQ(with.ldr.rgba, without.ldr.rgba);
  // And without terrain, both compositing orders.
  CloudVolume zero = blob_volume(0.0);
  for (View v : {View{"ahead", {0, 400, 0}, 25, 35}, View{"behind", {0, 400, 0}, 40, 150}}) {
    RenderResult a = r.render(spec_for(v, scene_with(zero), 83));
    RenderResult b = r.render(spec_for(v, scene_with(std::nullopt), 83));
    EXPECT_EQ(a.hdr.rgba, b.hdr.rgba) << v.name;
  }
}

TEST_F(CloudTest, CumulusOverSkyAndTerrainIsFiniteAndHidesWhatIsBehind) {
  Renderer r(validated());
  auto scene = std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/cumulus.gltf"));
  FrameSpec s = spec_from_scene(scene);
  s.width = 96;
  s.height = 54;
  clouds_only(s);
  EXPECT_EQ(s.cloud_slices, 83u);  // the scene's
  RenderResult with = r.render(s);
  expect_finite_non_negative(with, "cumulus");
  Scene none = *scene;
  none.clouds.reset();
  FrameSpec s2 = s;
  s2.scene = std::make_shared<const Scene>(std::move(none));
  RenderResult without = r.render(s2);
  size_t changed = 0;
  for (size_t i = 0; i < with.hdr.rgba.size(); ++i)
    changed += std::abs(with.hdr.rgba[i] - without.hdr.rgba[i]) > 1e-3f * without.hdr.rgba[i];
  EXPECT_GT(changed, with.hdr.rgba.size() / 20) << "the clouds should cover part of the view";
}

// The attenuation pass on its own (and the interface probe), for readback.
struct AttenuationRun {
  std::vector<std::vector<float>> layers;  // RGBA per texel, per layer
  std::vector<glm::vec4> probed;           // cloud_transmittance_to_sun at the probe points
};

AttenuationRun run_attenuation(const DeviceOptions& options, const FrameSpec& spec,
                               const std::vector<glm::dvec3>& probe_world) {
  AttenuationRun out;
  auto d = create_device(options);
  gpu::FrameUniforms u = make_uniforms(spec);
  Buffer ubo = create_buffer(*d, "ubo", sizeof(u), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true);
  std::memcpy(ubo.mapped, &u, sizeof(u));
  const size_t n_probe = std::max<size_t>(1, probe_world.size());
  Buffer points = create_buffer(*d, "probe_points", n_probe * sizeof(glm::vec4),
                                VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  auto* pts = static_cast<glm::vec4*>(points.mapped);
  for (size_t i = 0; i < probe_world.size(); ++i)
    pts[i] = glm::vec4(glm::vec3(probe_world[i] - spec.camera.position), 0.f);
  const CloudVolume& vol = *spec.scene->clouds;
  Image density = upload_cloud_density(*d, vol);

  Graph g("attenuation");
  ImageHandle dens = g.import_image(cloud_density_desc(vol), {Access::SampledFragment, true});
  const CloudSlicing sl = cloud_slicing(spec);
  ImageHandle att = g.create_image(cloud_attenuation_desc(sl.count));
  att = cloud_attenuation_pass(g, dens, att);
  PassId probe = g.add_pass("clouds_probe", PassType::Compute);
  g.read(probe, att, Access::SampledCompute);
  g.set_side_effect(probe);
  g.set_record(probe, [att, &points, n_probe](PassContext& ctx) {
    const Pipeline& p = ctx.pipeline("clouds_probe", [](Device& dev) {
      return create_compute_pipeline(
          dev, "clouds_probe", "clouds_probe.comp",
          {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
           {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
           {2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT}},
          0);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, p.pipeline);
    DescriptorWriter()
        .uniform(0, ctx.uniforms)
        .sampled(1, ctx.image(att).view, ctx.layout(att), ctx.device.linear_clamp)
        .storage_buffer(2, points)
        .push(ctx.device, ctx.cmd, p);
    vkCmdDispatch(ctx.cmd, uint32_t((n_probe + 63) / 64), 1, 1);
    VkMemoryBarrier2 host{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    host.srcStageMask = VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT;
    host.srcAccessMask = VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT;
    host.dstStageMask = VK_PIPELINE_STAGE_2_HOST_BIT;
    host.dstAccessMask = VK_ACCESS_2_HOST_READ_BIT;
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = 1;
    dep.pMemoryBarriers = &host;
    vkCmdPipelineBarrier2(ctx.cmd, &dep);
  });
  g.export_image(att, Access::TransferSrc);
  CompileResult c =
      g.compile(spec.width, spec.height, [&](VkFormat f) { return format_features(*d, f); });
  EXPECT_TRUE(c.ok()) << c.error_text();
  if (c.ok()) {
    ImagePool pool;
    PipelineCache pipelines;
    prepare_images(*d, g, *c.graph, pool, {{dens.id, &density}});
    VkCommandBuffer cmd = begin_commands(*d);
    record_graph(*d, pipelines, ubo, g, *c.graph, pool, cmd);
    submit_and_wait(*d, cmd);
    const Image& img = *pool.bound.at(att.id);
    for (uint32_t layer = 0; layer < img.layers; ++layer)
      out.layers.push_back(to_rgba32f(
          readback_image(*d, img, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                         VK_PIPELINE_STAGE_2_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_READ_BIT, layer),
          img.format));
    for (size_t i = 0; i < probe_world.size(); ++i) out.probed.push_back(pts[i]);
    vkDeviceWaitIdle(d->device);
    destroy_pool(*d, pool);
    destroy_pipelines(*d, pipelines);
  }
  destroy_image(*d, density);
  destroy_buffer(*d, points);
  destroy_buffer(*d, ubo);
  return out;
}

TEST_F(CloudTest, OpaqueCloudStaysFiniteAndItsAttenuationSaturatesAtZero) {
  const CloudVolume opaque = blob_volume(1e4);
  Renderer r(validated());
  for (View v : {View{"ahead", {0, 400, 0}, 25, 35}, View{"behind", {0, 400, 0}, 40, 150}}) {
    FrameSpec s = spec_for(v, scene_with(opaque), 83);
    RenderResult res = r.render(s);
    expect_finite_non_negative(res, v.name);
  }
  FrameSpec s = spec_for(View{"ahead", {0, 400, 0}, 25, 35}, scene_with(opaque), 83);
  AttenuationRun run = run_attenuation(validated(), s, {});
  ASSERT_EQ(run.layers.size(), 83u);
  const CloudSlicing sl = cloud_slicing(s);
  const CloudMedium m = cloud_medium(opaque, 4.0);
  const glm::dvec3 l = glm::normalize(s.sun_direction);
  size_t texels = run.layers[0].size() / 4, shadowed = 0, clear = 0;
  for (size_t t = 0; t < texels; ++t) {
    float previous = 1.f;
    for (const auto& layer : run.layers) {
      // The buffer is one channel (R16F: r = G, passes/clouds.cpp); the
      // readback widens it to RGBA, so only r holds G.
      const float g = layer[t * 4];
      ASSERT_TRUE(std::isfinite(g));
      ASSERT_GE(g, 0.f);
      ASSERT_LE(g, previous) << "G_p must not grow away from the sun";
      previous = g;
    }
    // Behind the cloud, against the CPU's optical depth along the texel's
    // sun ray: where that exceeds 69 (G < 1e-30) the buffer holds exactly 0.
    // (Where the CPU sees no cloud at all the GPU may: lavapipe's trilinear
    // weights have 8 fractional bits, so a voxel reaches 1/256 voxel further,
    // which at 1e4/m is visible. Rays far from the cloud hold exactly 1.)
    const uint32_t side = kCloudAttenuationSize;
    const glm::dvec2 uv((double(t % side) + 0.5) / side, (double(t / side) + 0.5) / side);
    const glm::dvec3 p0(glm::inverse(sl.sun_view) * glm::dvec4(uv, 0.0, 1.0));
    const double d_last = sl.d_max - sl.count * sl.spacing;
    const glm::dvec3 x = p0 - l * ((glm::dot(p0, sl.normal) - d_last) / glm::dot(l, sl.normal));
    const double cpu = cloud_reference_transmittance_to_sun(m, x + s.camera.position, l);
    const float last = run.layers.back()[t * 4];
    if (cpu < 1e-30) {
      EXPECT_EQ(last, 0.f) << "texel " << t;
      ++shadowed;
    }
    clear += last == 1.f;
  }
  EXPECT_GT(shadowed, texels / 10) << "the cloud should shadow part of the sun's view";
  EXPECT_GT(clear, texels / 10) << "and leave part of it lit";
}

TEST_F(CloudTest, AttenuationBufferGivesGpAtAnyDepthAlongTheSun) {
  const CloudVolume volume = blob_volume(0.2);  // optical depth ~2: G_p well inside (0, 1)
  FrameSpec s = spec_for(View{"ahead", {0, 400, 0}, 35, 20}, scene_with(volume), 256);
  CloudMedium m = cloud_medium(volume, 8.0);
  const glm::dvec3 l = glm::normalize(s.sun_direction);
  // Points inside the box, above it toward the sun (G = 1), below its shadow
  // (the whole path), and far beside it (1).
  std::vector<glm::dvec3> points;
  uint32_t seed = 12345;
  auto uniform = [&] {
    seed = seed * 1664525u + 1013904223u;
    return double(seed >> 8) / double(1u << 24);
  };
  for (int i = 0; i < 200; ++i) {
    glm::dvec3 unit(0.1 + 0.8 * uniform(), 0.1 + 0.8 * uniform(), 0.1 + 0.8 * uniform());
    glm::dvec3 p = glm::dvec3(volume.unit_cube_to_world * glm::dvec4(unit, 1.0));
    if (i % 4 == 1) p -= l * 1500.0;  // beyond the cloud, in its shadow
    if (i % 4 == 2) p += l * 2500.0;  // on the sun's side of it
    points.push_back(p);
  }
  points.push_back({20000, 100, 20000});
  AttenuationRun run = run_attenuation(validated(), s, points);
  ASSERT_EQ(run.probed.size(), points.size());
  double worst = 0, sum2 = 0;
  int partial = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double expected = cloud_reference_transmittance_to_sun(m, points[i], l);
    const double got = run.probed[i].x;
    EXPECT_GE(got, 0.0);
    EXPECT_LE(got, 1.0);
    worst = std::max(worst, std::abs(got - expected));
    sum2 += (got - expected) * (got - expected);
    partial += expected > 0.05 && expected < 0.95;
    if (i % 4 == 2 || i + 1 == points.size()) {
      EXPECT_EQ(got, 1.0) << "point " << i;
    }
  }
  const double rms = std::sqrt(sum2 / double(points.size()));
  std::cout << "G_p from the attenuation buffer (256 slices): RMS error " << rms << ", worst "
            << worst << " over " << points.size() << " points (" << partial << " partial)\n";
  EXPECT_GT(partial, 40);
  EXPECT_LT(rms, 0.02);
  EXPECT_LT(worst, 0.1);
}

// ---- a cloud's edge, per pixel ----------------------------------------------------

// A round cloud with a cumulus-like edge at 50 m voxels: core extinction
// 0.01 /m (the sample scene's density scale), falling to 0 over the outer 40%
// of its 1 km radius by a smoothstep, in a box 2.4 km tall and deep and
// `width` km wide: 9.6 puts 75 m of the sun's view in an attenuation texel,
// as the cumulus scene's box puts 100 m.
CloudVolume edge_volume(double width) {
  CloudVolume v;
  v.dims = {uint32_t(width * 20.0 + 0.5), 48, 48};
  v.density_scale = 0.01;
  v.density.resize(v.voxel_count());
  const glm::dvec3 size(width * 1000.0, 2400.0, 2400.0);
  for (uint32_t z = 0; z < v.dims.z; ++z)
    for (uint32_t y = 0; y < v.dims.y; ++y)
      for (uint32_t x = 0; x < v.dims.x; ++x) {
        glm::dvec3 q = ((glm::dvec3(x, y, z) + 0.5) / glm::dvec3(v.dims) - 0.5) * size;
        double r = glm::length(q) / 1000.0, t = std::clamp((1.0 - r) / 0.4, 0.0, 1.0);
        v.density[(size_t(z) * v.dims.y + y) * v.dims.x + x] = float(0.01 * t * t * (3 - 2 * t));
      }
  // A small puff at the far end, out of view, so the occupied box (to which
  // the slicing and the sun's view are fitted, occupied_unit_box) is as wide
  // as the volume.
  for (uint32_t x = v.dims.x - 3; x < v.dims.x; ++x)
    v.density[(size_t(v.dims.z / 2) * v.dims.y + v.dims.y / 2) * v.dims.x + x] = 0.005f;
  v.unit_cube_to_world = glm::dmat4(1.0);
  for (int k = 0; k < 3; ++k) v.unit_cube_to_world[k][k] = size[k];
  v.unit_cube_to_world[3] = glm::dvec4(-0.5 * size.x, 1800, -7200, 1);
  return v;
}

// Per band of the reference's opacity 1 - T_c: the GPU's mean radiance over
// the reference's (what the cloud adds and what it hides, together), and the
// reference's mean cloud radiance L - T B (what the cloud itself sends).
struct EdgeBands {
  static constexpr int kBands = 4;
  static constexpr double kEdges[kBands + 1] = {0.02, 0.2, 0.5, 0.9, 1.0};
  double gpu[kBands] = {}, ref[kBands] = {}, cloud[kBands] = {};
  size_t pixels[kBands] = {};
  double ratio(int b) const { return gpu[b] / ref[b]; }
  double cloud_mean(int b) const { return cloud[b] / double(pixels[b]); }
};

EdgeBands edge_bands(const RenderResult& gpu, const RenderResult& cloud_free,
                     const Reference& ref) {
  EdgeBands e;
  for (size_t p = 0; p < ref.rays.size(); ++p) {
    const CloudRay& r = ref.rays[p];
    const double opacity = 1.0 - r.transmittance;
    for (int b = 0; b < EdgeBands::kBands; ++b) {
      if (!(opacity > EdgeBands::kEdges[b] && opacity <= EdgeBands::kEdges[b + 1])) continue;
      ++e.pixels[b];
      for (int c = 0; c < 3; ++c) {
        const double bg = cloud_free.hdr.rgba[p * 4 + c];
        e.gpu[b] += gpu.hdr.rgba[p * 4 + c];
        e.ref[b] += r.transmittance * bg + r.radiance[c];
        e.cloud[b] += r.radiance[c] / 3.0;
      }
    }
  }
  return e;
}

// The bright rim at a cloud's silhouette, measured: a narrow view of the
// edge of edge_volume (the cloud 6 km away, 9 degrees tall: 20 m a pixel),
// the sun behind the cloud 8 degrees above the view's centre (as in the
// cumulus scene) and beside it (90 degrees), rendered with the scene's 83
// slices and compared pixel by pixel with the CPU ray march, in bands of the
// reference's opacity. Measured: the GPU within 1.2% of the reference in the
// edge's bands (opacity up to 0.9; 0.2% with the sun beside) and 2.4% above
// it in the opaque core (G_p there is tiny and the 75 m attenuation texels
// blend in a little of their lit neighbours): the slices add no rim. The
// reference's rim itself: with the sun behind, the cloud sends 6.7x as much
// light from its translucent edge (opacity 0.5-0.9) as from its opaque core
// (forward Mie scattering of sunlight that crossed only the thin fringe, G
// near 1, against the core's ambient term); with the sun beside it the edge
// sends 0.76x the core's. So the rim is the model's, not an artifact: kept.
TEST_F(CloudTest, SilhouetteRimIsTheReferencesForwardScattering) {
  Renderer r(validated());
  for (double width : {9.6}) {
    const CloudVolume volume = edge_volume(width);
    const glm::dvec3 centre(0, 3000, -6000);
    for (double sun_angle : {8.0, 90.0}) {
      FrameSpec s;
      s.width = 64;
      s.height = 48;
      const glm::dvec3 eye(0, 3000, 0), target = centre + glm::dvec3(900, 0, 0);
      s.camera = camera_looking_at(eye, target, 9.0 * kDeg);
      s.camera.znear = 1.0;
      const glm::dvec3 f = glm::normalize(target - eye);
      const glm::dvec3 side = glm::normalize(glm::cross(f, glm::dvec3(0, 1, 0)));
      const double a = sun_angle * kDeg;
      // Rotated about the horizontal axis, so the sun stands above the view.
      s.sun_direction = glm::normalize(std::cos(a) * f + std::sin(a) * glm::cross(side, f));
      s.cloud_slices = 83;
      s.cloud_ambient = 0.8;
      clouds_only(s);
      FrameSpec empty = s;
      s.scene = scene_with(volume);
      empty.scene = scene_with(std::nullopt);
      RenderResult gpu = r.render(s), cloud_free = r.render(empty);
      const Reference ref = reference_image(s, volume, 2.0);
      const EdgeBands e = edge_bands(gpu, cloud_free, ref);
      for (int b = 0; b < EdgeBands::kBands; ++b) {
        std::cout << width << " km box, sun " << sun_angle << " deg from the view, opacity ("
                  << EdgeBands::kEdges[b] << ", " << EdgeBands::kEdges[b + 1]
                  << "]: " << e.pixels[b] << " pixels, GPU / reference " << e.ratio(b)
                  << ", reference cloud radiance " << e.cloud_mean(b) << "\n";
        ASSERT_GT(e.pixels[b], 20u) << "band " << b;
        EXPECT_NEAR(e.ratio(b), 1.0, 0.03) << "band " << b;
      }
      const double rim = e.cloud_mean(2) / e.cloud_mean(3);  // edge over core
      if (sun_angle < 45.0)
        EXPECT_GT(rim, 3.0) << "forward scattering should light the edge";
      else
        EXPECT_LT(rim, 1.0) << "no forward peak: the edge is thinner, so darker";
    }
  }
}

// ---- fisheye ---------------------------------------------------------------------

// The direction of pixel (x, y) of the equidistant fisheye (glsl/view.glsl).
std::optional<glm::dvec3> fisheye_dir(uint32_t x, uint32_t y, uint32_t w, uint32_t h) {
  const double u = 2.0 * (x + 0.5) / w - 1.0, v = -(2.0 * (y + 0.5) / h - 1.0);
  const double r = std::sqrt(u * u + v * v);
  if (r > 1.0) return std::nullopt;
  if (r == 0.0) return glm::dvec3(0, 1, 0);
  const double theta = r * std::numbers::pi / 2;
  return glm::dvec3(std::sin(theta) * u / r, std::cos(theta), -std::sin(theta) * v / r);
}

// Clouds in a fisheye view (per-pixel march, passes/clouds.h): the blob
// overhead, against the CPU ray march along the fisheye's rays, the sun at
// two altitudes; nothing drawn outside the disk. Measured: relative RMSE of
// the image 0.013 and 0.025, of the cloud's change 0.015 and 0.027 (sun at
// 35 and 70 degrees); before, no cloud was drawn (the change's error was 1).
TEST_F(CloudTest, FisheyeShowsTheCloudsAsTheReferenceDoes) {
  const CloudVolume volume = blob_volume(1.0);
  Renderer r(validated());
  for (double sun_alt : {35.0, 70.0}) {
    FrameSpec s = spec_for(View{"fisheye", {0, 400, -5000}, sun_alt, 30}, scene_with(volume), 83);
    s.projection = Projection::Fisheye;
    s.width = s.height = 64;
    FrameSpec empty = s;
    empty.scene = scene_with(std::nullopt);
    RenderResult gpu = r.render(s), cloud_free = r.render(empty);
    expect_finite_non_negative(gpu, "fisheye");
    EXPECT_NE(gpu.graph_text.find("cloud_march"), std::string::npos) << gpu.graph_text;
    Reference ref;
    CloudMedium m = cloud_medium(volume, 4.0);
    CloudLight light;
    light.atmosphere = s.atmosphere;
    light.sun_direction = glm::normalize(s.sun_direction);
    light.ambient = s.cloud_ambient;
    ref.rays.resize(size_t(s.width) * s.height);
    size_t outside_changed = 0;
    for (uint32_t y = 0; y < s.height; ++y)
      for (uint32_t x = 0; x < s.width; ++x) {
        const size_t p = size_t(y) * s.width + x;
        auto dir = fisheye_dir(x, y, s.width, s.height);
        if (dir) {
          ref.rays[p] = cloud_reference_ray(m, light, s.camera.position, *dir);
        } else {
          for (int c = 0; c < 4; ++c) outside_changed += gpu.hdr.rgba[p * 4 + c] != 0.f;
        }
      }
    EXPECT_EQ(outside_changed, 0u) << "outside the fisheye's disk";
    const Errors e = compare(gpu, cloud_free, ref);
    std::cout << "fisheye, sun altitude " << sun_alt << ": relative RMSE " << e.image
              << " of the image, " << e.cloud << " of the cloud's change, over " << e.pixels
              << " pixels\n";
    EXPECT_GT(e.pixels, 200u) << "the cloud should fill a good part of the sky overhead";
    EXPECT_LT(e.image, 0.05);
    EXPECT_LT(e.cloud, 0.1);
  }
}

}  // namespace
}  // namespace shafts
