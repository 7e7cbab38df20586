#include "bench/floors.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "engine/vk/pass_builder.h"
#include "engine/vk/record.h"
#include "engine/vk/resources.h"

namespace shafts {
namespace {

constexpr VkFormat kRgba16f = VK_FORMAT_R16G16B16A16_SFLOAT;
// Full-screen layers of the blend floor: enough that the pass's own fixed
// cost (render pass begin and end, one clear) is small beside its fragments.
constexpr uint32_t kBlendLayers = 8;
// The triangle floor's grid: cells of 4 x 4 pixels, two triangles each (8
// pixels a triangle, the order of the valley terrain's ~73k triangles on a
// 640x480 screen), drawn kTriangleInstances times, nearer each time.
constexpr uint32_t kTriangleCell = 4;
constexpr uint32_t kTriangleInstances = 4;
// The volume fetched: the size of a camera-space scattering volume (froxels),
// RGBA16F, 8 MiB, larger than the host's last-level cache share of one core.
constexpr uint32_t kVolumeSize[3] = {128, 128, 64};

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// A full-screen pass of `frag` (fullscreen.vert) over `target`, optionally
// sampling `input`, drawn `draws` times with `blend`.
ImageHandle full_screen_pass(Graph& g, const char* name, const char* frag, ImageHandle target,
                             Access target_access, std::optional<ImageHandle> input,
                             Access input_access, Sampler sampler, uint32_t draws, Blend blend) {
  PassBuilder b(g, name, PassType::Graphics);
  if (input) b.sampled(*input, input_access, sampler);
  ImageHandle out = b.attach(target, target_access, {}, LoadOp::DontCare);
  b.record([name, frag, draws, blend](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = frag;
      desc.bindings = bind.layout();
      desc.color_formats = {kRgba16f};
      desc.blend = blend;
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    for (uint32_t i = 0; i < draws; ++i) vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

// One floor pass: its graph pass, the floor it measures and what it counts.
struct FloorPass {
  const char* pass;
  const char* name;
  const char* what;
  const char* unit;
  int64_t geometric_units;  // without counters
  bool depth_only;          // no fragment shader: fragments from depth_only_fragments
};

// The floor passes in the order Floors::measures lists them (the triangles
// last: their own cost is taken from the depth fill's).
std::vector<FloorPass> floor_passes(uint32_t width, uint32_t height, uint32_t cols, uint32_t rows) {
  const int64_t px = int64_t(width) * height;
  return {
      {"floor_fill", "fill", "full-screen triangle, constant RGBA16F colour", "fragment", px,
       false},
      {"floor_blend", "blend",
       "full-screen triangles drawn 8 times, additive RGBA16F blend, constant colour", "fragment",
       px * kBlendLayers, false},
      {"floor_shadow_fetch", "shadow fetch",
       "full-screen triangle, one shadow compare per fragment, RGBA16F written", "fragment", px,
       false},
      {"floor_volume_fetch", "volume fetch",
       "full-screen triangle, one filtered fetch of a 128x128x64 RGBA16F 3D texture per "
       "fragment, written",
       "fragment", px, false},
      {"floor_depth_fill", "depth fill",
       "full-screen triangles drawn 8 times, depth only (no fragment shader), test ALWAYS",
       "fragment", px * kBlendLayers, true},
      {"floor_triangles", "triangles",
       "grid of 4x4-pixel cells, 2 triangles each, 4 layers, depth only; less its fragments "
       "at the depth-fill floor",
       "triangle", int64_t(cols) * rows * 2 * kTriangleInstances, true},
  };
}

// The volume the volume fetch samples, uploaded once: a pattern of finite
// halves in [1, 2).
Image create_floor_volume(Device& d) {
  ImageCreateInfo vinfo;
  vinfo.name = "floor_volume";
  vinfo.format = kRgba16f;
  vinfo.type = VK_IMAGE_TYPE_3D;
  vinfo.extent = {kVolumeSize[0], kVolumeSize[1], kVolumeSize[2]};
  vinfo.usage = VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT;
  Image volume = create_image(d, vinfo);
  std::vector<uint16_t> texels(size_t(kVolumeSize[0]) * kVolumeSize[1] * kVolumeSize[2] * 4);
  for (size_t i = 0; i < texels.size(); ++i) texels[i] = uint16_t(0x3c00 + (i * 7919) % 1024);
  upload_image(d, volume, texels.data(), texels.size() * sizeof(uint16_t),
               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
               VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
  return volume;
}

// The triangle floor: a grid of cols x rows cells, depth only, as the shadow map.
ImageHandle triangles_pass(Graph& g, ImageHandle depth, uint32_t cols, uint32_t rows) {
  PassBuilder b(g, "floor_triangles", PassType::Graphics);
  ClearValue clear;
  clear.depth = 1.f;
  depth = b.attach(depth, Access::DepthAttachmentWrite, clear);
  b.record([cols, rows](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("floor_triangles", [&](Device& dev) {
      GraphicsPipelineDesc desc;
      desc.name = "floor_triangles";
      desc.vertex_shader = "floor_triangles.vert";
      desc.fragment_shader = nullptr;  // depth only, as the shadow map
      desc.bindings = bind.layout();
      desc.push_constant_size = 16;
      desc.depth_format = VK_FORMAT_D32_SFLOAT;
      desc.depth_test = desc.depth_write = true;
      desc.depth_compare = VK_COMPARE_OP_LESS;
      return create_graphics_pipeline(dev, desc);
    });
    bind.push(ctx, pipe);
    const uint32_t push[4] = {cols, rows, kTriangleInstances, 0};
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof push, push);
    vkCmdDraw(ctx.cmd, cols * rows * 6, kTriangleInstances, 0, 0);
  });
  return depth;
}

// Depth only, no fragment shader, kBlendLayers full-screen layers with the
// test ALWAYS (each layer writes): what a depth-only pass (the shadow map)
// costs per fragment, and what the triangle floor's own fragments cost.
ImageHandle depth_fill_pass(Graph& g, ImageHandle depth_layers) {
  PassBuilder b(g, "floor_depth_fill", PassType::Graphics);
  ClearValue clear;
  clear.depth = 1.f;
  depth_layers = b.attach(depth_layers, Access::DepthAttachmentWrite, clear);
  b.record([](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("floor_depth_fill", [&](Device& dev) {
      GraphicsPipelineDesc desc;
      desc.name = "floor_depth_fill";
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = nullptr;
      desc.bindings = bind.layout();
      desc.depth_format = VK_FORMAT_D32_SFLOAT;
      desc.depth_test = desc.depth_write = true;
      desc.depth_compare = VK_COMPARE_OP_ALWAYS;
      return create_graphics_pipeline(dev, desc);
    });
    bind.push(ctx, pipe);
    for (uint32_t i = 0; i < kBlendLayers; ++i) vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return depth_layers;
}

// Every floor pass into `g`; returns the imported volume's handle.
ImageHandle add_floor_passes(Graph& g, uint32_t cols, uint32_t rows) {
  ImageDesc vdesc{"floor_volume", kRgba16f,
                  ImageExtent::absolute(kVolumeSize[0], kVolumeSize[1], kVolumeSize[2]), 1,
                  VK_IMAGE_TYPE_3D};
  ImageHandle vol = g.import_image(vdesc, {Access::SampledFragment, true});
  ImageHandle depth = g.create_image({"floor_depth", VK_FORMAT_D32_SFLOAT});
  ImageHandle depth_layers = g.create_image({"floor_depth_layers", VK_FORMAT_D32_SFLOAT});
  // One target per floor that writes over its target, and each exported, so
  // the graph culls none of them as writes nobody reads.
  ImageHandle color = g.create_image({"floor_color", kRgba16f});
  ImageHandle shadow_out = g.create_image({"floor_shadow_out", kRgba16f});
  ImageHandle volume_out = g.create_image({"floor_volume_out", kRgba16f});
  depth = triangles_pass(g, depth, cols, rows);
  depth_layers = depth_fill_pass(g, depth_layers);
  color = full_screen_pass(g, "floor_fill", "floor_fill.frag", color, Access::ColorAttachmentWrite,
                           std::nullopt, Access::None, Sampler::Nearest, 1, Blend::None);
  color =
      full_screen_pass(g, "floor_blend", "floor_fill.frag", color, Access::ColorAttachmentBlend,
                       std::nullopt, Access::None, Sampler::Nearest, kBlendLayers, Blend::Additive);
  shadow_out = full_screen_pass(g, "floor_shadow_fetch", "floor_shadow_fetch.frag", shadow_out,
                                Access::ColorAttachmentWrite, depth, Access::DepthSampledFragment,
                                Sampler::ShadowCompare, 1, Blend::None);
  volume_out = full_screen_pass(g, "floor_volume_fetch", "floor_volume_fetch.frag", volume_out,
                                Access::ColorAttachmentWrite, vol, Access::SampledFragment,
                                Sampler::Linear, 1, Blend::None);
  g.export_image(color, Access::TransferSrc);
  g.export_image(depth_layers, Access::TransferSrc);
  g.export_image(shadow_out, Access::TransferSrc);
  g.export_image(volume_out, Access::TransferSrc);
  return vol;
}

// The counting frame's counts into each floor's units (where counted);
// returns the triangle floor's depth fragments (-1: not counted).
int64_t take_floor_counts(Device& d, GpuTimer& timer, const std::vector<FloorPass>& passes,
                          Floors& floors) {
  int64_t triangle_fragments = -1;
  std::vector<PassCounters> counts = timer.read_counters(d);
  for (size_t k = 0; k < timer.names.size(); ++k)
    for (size_t m = 0; m < passes.size(); ++m) {
      if (timer.names[k] != passes[m].pass) continue;
      const PassCounters& c = counts[k];
      FloorMeasure& fm = floors.measures[m];
      const int64_t fragments = passes[m].depth_only ? depth_only_fragments(c) : c.fragments_shaded;
      const int64_t n = fm.unit == "triangle" ? c.triangles : fragments;
      if (n > 0) {
        fm.units = n;
        fm.counted = true;
        fm.counted_as = fm.unit == "triangle"             ? "triangles"
                        : fragments == c.fragments_shaded ? "fragments shaded"
                                                          : "fragments written";
      }
      if (passes[m].pass == std::string("floor_triangles")) triangle_fragments = fragments;
    }
  return triangle_fragments;
}

// What rendering the floor graph needs beside it, released together.
struct FloorRendering {
  GpuTimer timer;
  ImagePool pool;
  PipelineCache pipelines;
  Buffer ubo;
};

// Renders warmup + frames frames of the compiled floor graph; the counted
// ones' GPU time per unit into `floors`, then each triangle's own cost.
void time_floor_frames(Device& d, const Graph& g, const CompiledGraph& compiled, FloorRendering& fr,
                       const std::vector<FloorPass>& passes, int warmup, int frames,
                       Floors& floors) {
  const int counting_frame = std::max(warmup - 1, 0);
  int64_t triangle_fragments = -1;  // the triangle floor's depth fragments, counted
  for (int f = 0; f < warmup + frames; ++f) {
    VkCommandBuffer cmd = begin_commands(d);
    fr.timer.reset(cmd);
    RecordOptions o;
    o.timer = &fr.timer;
    o.counters = f == counting_frame;
    record_graph(d, fr.pipelines, fr.ubo, g, compiled, fr.pool, cmd, o);
    submit_and_wait(d, cmd);
    std::map<std::string, double> ms;
    for (auto& [name, t] : fr.timer.read_ms(d)) ms[name] = t;
    if (o.counters) triangle_fragments = take_floor_counts(d, fr.timer, passes, floors);
    if (f < warmup) continue;
    for (size_t m = 0; m < passes.size(); ++m)
      floors.measures[m].ns.push_back(ms.at(passes[m].pass) * 1e6 /
                                      double(std::max<int64_t>(floors.measures[m].units, 1)));
  }
  // A triangle's own cost: the triangle pass less its depth fragments at
  // the depth-fill floor's median (a per-frame value would carry that
  // frame's noise into the difference), at least 0.
  FloorMeasure& tri = floors.measures.back();  // triangles: the last
  if (auto depth_ns = floors.median_ns("depth fill"); depth_ns && triangle_fragments > 0)
    for (double& ns : tri.ns)
      ns = std::max(0.0, ns * double(tri.units) - double(triangle_fragments) * *depth_ns) /
           double(tri.units);
}

}  // namespace

std::optional<double> Floors::median_ns(const std::string& name) const {
  for (const FloorMeasure& m : measures)
    if (m.name == name && !m.ns.empty()) return median_of(m.ns);
  return std::nullopt;
}

Floors measure_floors(Device& d, uint32_t width, uint32_t height, int warmup, int frames) {
  Floors floors;
  floors.width = width;
  floors.height = height;
  const uint32_t cols = (width + kTriangleCell - 1) / kTriangleCell;
  const uint32_t rows = (height + kTriangleCell - 1) / kTriangleCell;
  Image volume = create_floor_volume(d);
  Graph g("floors");
  const ImageHandle vol = add_floor_passes(g, cols, rows);
  CompileResult compiled =
      g.compile(width, height, [&](VkFormat f) { return format_features(d, f); });
  if (!compiled.ok()) {
    destroy_image(d, volume);
    throw std::runtime_error("bench --floors: " + compiled.error_text());
  }
  const std::vector<FloorPass> passes = floor_passes(width, height, cols, rows);
  for (const FloorPass& p : passes)
    floors.measures.push_back(
        {p.name, p.what, p.unit, p.geometric_units, false, "not counted", {}});

  FloorRendering fr{create_gpu_timer(d, "floor_timer", 8),
                    {},
                    {},
                    create_buffer(d, "floor_ubo", 256, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, true)};
  auto release = [&] {
    vkDeviceWaitIdle(d.device);
    destroy_pool(d, fr.pool);
    destroy_pipelines(d, fr.pipelines);
    destroy_buffer(d, fr.ubo);
    destroy_gpu_timer(d, fr.timer);
    destroy_image(d, volume);
  };
  try {
    if (!fr.timer.supported())
      throw std::runtime_error("bench --floors: the device has no timestamps");
    prepare_images(d, g, *compiled.graph, fr.pool, {{vol.id, &volume}});
    time_floor_frames(d, g, *compiled.graph, fr, passes, warmup, frames, floors);
  } catch (...) {
    release();
    throw;
  }
  release();
  return floors;
}

// The model. A pass's floor is what its counted work would cost if each unit
// of it cost what the matching floor pass measured per unit (medians):
//  - a slice pass (a graphics pass whose name starts with "shafts"): every
//    fragment it shades x (blend + volume fetch - fill): a fragment that
//    blends additively into RGBA16F (the blend floor) and whose I_v is one
//    3D-texture fetch (what the fetch adds over the constant colour of the
//    fill floor), plus its triangles. The slices' shadow lookup is left out:
//    it is the floor of the work if I_v and visibility came from one fetch.
//  - a depth-only pass (the shadow map): fragments x depth fill + triangles
//    x triangle.
//  - any other graphics pass (terrain, sky, cloud passes): fragments x fill
//    + triangles x triangle. The terrain's aerial perspective and PCF are
//    left out, so its ratio says how far its shading is from a pass that
//    only writes.
//  - compute passes: no counters, no floor.
// Fragments are those the device counts as shaded: lavapipe counts 16 per
// 4x4-pixel block a triangle touches (the granularity its shaders run at),
// the floors included, so the model counts in the same unit. Depth-only
// passes count as depth_only_fragments says, floors and shadow map alike. The fetch's
// share (volume fetch - fill) is taken as at least 0, so noise cannot make
// the floor less than the blend alone.
int64_t depth_only_fragments(const PassCounters& c) {
  return c.fragments_shaded > 0 ? c.fragments_shaded : c.fragments_written;
}

std::optional<PassFloor> pass_floor(const Floors& floors, const std::string& pass,
                                    const PassCounters& c) {
  if (c.fragments_shaded < 0 || c.triangles < 0) return std::nullopt;
  const auto fill = floors.median_ns("fill"), blend = floors.median_ns("blend"),
             fetch = floors.median_ns("volume fetch"), depth = floors.median_ns("depth fill"),
             tri = floors.median_ns("triangles");
  if (!fill || !blend || !fetch || !depth || !tri) return std::nullopt;
  const double triangles = double(c.triangles) * *tri, fragments = double(c.fragments_shaded);
  if (pass.rfind("shafts", 0) == 0)
    return PassFloor{(fragments * (*blend + std::max(0.0, *fetch - *fill)) + triangles) * 1e-6,
                     "fragments x (blend + volume fetch - fill) + triangles x triangle"};
  if (pass == "shadow_map")
    return PassFloor{
        (double(std::max<int64_t>(depth_only_fragments(c), 0)) * *depth + triangles) * 1e-6,
        "fragments x depth fill + triangles x triangle"};
  return PassFloor{(fragments * *fill + triangles) * 1e-6,
                   "fragments x fill + triangles x triangle"};
}

}  // namespace shafts
