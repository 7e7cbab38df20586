#include "passes/shafts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "engine/core/numerics.h"
#include "engine/scene/shadow_fit.h"
#include "engine/scene/shaft_methods.h"
#include "engine/vk/pass_builder.h"
#include "passes/clouds.h"
#include "passes/epipolar.h"
#include "passes/froxel.h"
#include "passes/raymarch.h"
#include "passes/shadow_map.h"
#include "passes/shafts_cull.h"
#include "passes/shafts_fullvolume.h"
#include "passes/shafts_reduced.h"
#include "passes/shafts_subtract.h"

namespace shafts {
void set_shaft_uniforms(const FrameSpec& spec, const ShaftSlicing& s, gpu::FrameUniforms& u) {
  if (!spec.has_shafts()) return;
  u.shaft_normal = glm::vec3(s.normal);
  u.shaft_spacing = float(s.spacing);
  u.shaft_rho_r = float(s.rho_r);
  u.shaft_rho_m = float(s.rho_m);
  if (spec.has_terrain()) {
    const Box3& b = spec.scene->terrain->mesh.bounds;  // computed once, with the terrain
    u.shaft_occluder_min = glm::vec3(b.lo - spec.camera.position);
    u.shaft_occluder_max = glm::vec3(b.hi - spec.camera.position);
    u.shaft_occluder = SHAFTS_OCCLUDER_TERRAIN;
  }
}

// --- Graph -------------------------------------------------------------------

namespace {

// A graphics pass that only clears a depth image (no draws).
ImageHandle clear_depth_pass(Graph& g, const char* name, ImageHandle image, float value) {
  PassBuilder b(g, name, PassType::Graphics);
  ClearValue clear;
  clear.depth = value;
  return b.attach(image, Access::DepthAttachmentWrite, clear);
}

using SlicePush = gpu::SlicePush;  // glsl/shared_types.h, as the shaders read it
static_assert(kMaxSliceVertices == SHAFTS_MAX_SLICE_VERTICES);

}  // namespace

void declare_slice_inputs(PassBuilder& b, const SliceInputs& in) {
  b.uniforms(VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(in.gsun_table, Access::SampledFragment, Sampler::Linear)
      .sampled(in.shadow_map, Access::DepthSampledFragment, Sampler::ShadowCompare)
      .sampled(in.ray_end, Access::SampledFragment, Sampler::Nearest);
  if (in.cloud_attenuation)  // G_p
    b.sampled(*in.cloud_attenuation, Access::SampledFragment, Sampler::Linear);
  if (in.cloud_view_moments)
    b.sampled(*in.cloud_view_moments, Access::SampledFragment, Sampler::Nearest);
  b.sampled(in.scatter_volume.extinction, Access::SampledFragment, Sampler::Linear);
  if (in.cull_mask)
    b.attach_read(*in.cull_mask, Access::DepthStencilAttachmentRead);
  else if (in.depth)
    b.attach_read(*in.depth, Access::DepthAttachmentRead);
}

const Pipeline& slice_pipeline(PassContext& ctx, const PassBindings& bind,
                               const char* fragment_shader, VkFormat format, Blend blend,
                               SliceVariant variant) {
  // The variant is in the name: the context caches pipelines by name, and
  // each variant is its own pipeline.
  std::string name = std::string(fragment_shader) + "|" + std::to_string(int(format)) + "|" +
                     std::to_string(int(blend)) + "|" + shaft_density_name(variant.density) +
                     (variant.view_attenuation ? "" : "|no_view_attenuation") +
                     (variant.depth_tested ? "" : "|no_depth_test") +
                     (variant.cull_mask ? "|cull_mask" : "") +
                     (variant.interleaved ? "|interleaved" : "");
  return ctx.pipeline(name, [&](Device& d) {
    GraphicsPipelineDesc desc;
    desc.name = name;
    desc.vertex_shader = "shafts_slice.vert";
    desc.fragment_shader = fragment_shader;
    desc.bindings = bind.layout();
    desc.push_constant_size = sizeof(SlicePush);
    desc.color_formats = {format};
    desc.blend = blend;
    // Depth-tested against the terrain (shafts_slice.vert puts each slice at
    // its slab's front face), so the rasterizer drops the fragments whose
    // whole slab lies behind the ray's end before they are shaded.
    if (variant.cull_mask) {
      // Tested against the cull mask (passes/shafts_cull.h): the slice's depth
      // names its slab (shafts_slice.vert), the mask's depth the last slab
      // the pixel may shade and its stencil the first.
      desc.depth_format = VK_FORMAT_D32_SFLOAT_S8_UINT;
      desc.depth_test = true;
      desc.depth_write = false;
      desc.depth_compare = VK_COMPARE_OP_LESS_OR_EQUAL;
      desc.stencil_test = d.shader_stencil_export;
      desc.stencil_compare = VK_COMPARE_OP_GREATER_OR_EQUAL;  // reference k / q >= first / q
      desc.dynamic_stencil_reference = d.shader_stencil_export;
    } else if (variant.depth_tested) {
      desc.depth_format = VK_FORMAT_D32_SFLOAT;
      desc.depth_test = true;
      desc.depth_write = false;
      desc.depth_compare = VK_COMPARE_OP_GREATER_OR_EQUAL;  // reverse-Z: greater is nearer
    }
    desc.specialization = {
        {SHAFTS_SPEC_SHAFT_DENSITY,
         variant.density == ShaftDensity::Local ? SHAFTS_DENSITY_LOCAL : SHAFTS_DENSITY_CONSTANT},
        {SHAFTS_SPEC_VIEW_ATTENUATION,
         variant.view_attenuation ? SHAFTS_VIEW_ATTENUATION_ON : SHAFTS_VIEW_ATTENUATION_OFF},
        {SHAFTS_SPEC_SLICE_DEPTH,
         variant.cull_mask ? SHAFTS_SLICE_DEPTH_INDEX : SHAFTS_SLICE_DEPTH_NEAR_FACE},
        {SHAFTS_SPEC_SLICE_OFFSETS,
         variant.interleaved ? SHAFTS_SLICE_OFFSETS_INTERLEAVED : SHAFTS_SLICE_OFFSETS_MIDPOINT}};
    return create_graphics_pipeline(d, desc);
  });
}

void draw_slices(PassContext& ctx, const Pipeline& pipe, const PassBindings& bind,
                 const std::vector<SlicePolygon>& polygons, const SliceInputs& in) {
  bind.push(ctx, pipe);
  const bool stencil = in.variant.cull_mask && ctx.device.shader_stencil_export;
  for (const SlicePolygon& p : polygons) {
    SlicePush push{};
    for (size_t i = 0; i < p.ndc.size() && i < kMaxSliceVertices; ++i)
      push.polygon[i] = glm::vec2(p.ndc[i]);
    push.plane_distance = float(p.d);
    push.vertex_count = uint32_t(p.ndc.size());
    push.thickness = float(p.thickness);
    push.slice_index = p.index;
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof(push), &push);
    if (stencil)
      vkCmdSetStencilReference(ctx.cmd, VK_STENCIL_FACE_FRONT_AND_BACK, p.index / in.stencil_step);
    vkCmdDraw(ctx.cmd, uint32_t(3 * (p.ndc.size() - 2)), 1, 0, 0);
  }
}

ShaftResult shafts_clamp_pass(Graph& g, ImageHandle hdr, ImageHandle stats) {
  ImageHandle out = hdr, st = stats;
  ComputePass(g, "shafts_clamp", "shafts_clamp.comp")
      .storage(out, Access::StorageReadWriteCompute)
      .storage(st, Access::StorageWriteCompute)
      .dispatch_over(out);
  return {out, st};
}

ImageDesc shaft_ray_end_desc() {
  return {"shafts_ray_end", VK_FORMAT_R32G32_SFLOAT, ImageExtent::relative()};
}

ImageHandle shafts_ray_end_pass(Graph& g, ImageHandle depth) {
  ImageHandle out = g.create_image(shaft_ray_end_desc());
  ComputePass(g, "shafts_ray_end", "shafts_ray_end.comp")
      .uniforms()
      .sampled(depth, Access::DepthSampledCompute, Sampler::Nearest)
      .storage(out, Access::StorageWriteCompute)
      .dispatch_over(out);
  return out;
}

ShaftOutputs shafts_pass(Graph& g, const FrameSpec& spec, const ShaftSlicing& slicing,
                         const ShaftInputs& in) {
  if (!spec.has_shafts()) throw std::logic_error("shafts_pass: the frame has no shafts");
  ShaftOutputs out;
  out.stats = g.create_image({"shaft_stats", VK_FORMAT_R32_SFLOAT,
                              ImageExtent::absolute((spec.width + kLocalSize - 1) / kLocalSize,
                                                    (spec.height + kLocalSize - 1) / kLocalSize)});
  SliceInputs si;
  si.gsun_table = in.gsun_table;
  si.cloud_attenuation = in.cloud_attenuation;
  si.cloud_view_moments = in.cloud_view_moments;
  si.scatter_volume = in.scatter_volume;
  si.variant = {spec.shaft_density, spec.shaft_view_attenuation};
  // Interleaved offsets where the method takes them (kShaftMethodTraits),
  // and not at a reduced shaft scale: the blur's 5 reduced texels are 10
  // pixels there, and valley (192x108, n = 54, half scale) came out further
  // from the reference with it (relative L1 0.107) than with midpoints (0.078).
  const ShaftMethodTraits& method = shaft_method_traits(spec.shaft_method);
  si.variant.interleaved = spec.slice_offsets == SliceOffsets::Interleaved && method.slab_offsets &&
                           spec.shaft_scale >= 1.0;
  if (si.cloud_attenuation.has_value() != si.cloud_view_moments.has_value() && method.slices)
    throw std::logic_error("shafts_pass: clouds without their view moments");
  if (in.ray_end && in.shadow_map && in.depth) {
    si.ray_end = *in.ray_end;
    si.shadow_map = *in.shadow_map;
    si.depth = *in.depth;
  } else {  // clouds without terrain: every ray reaches the sky, nothing is shadowed by terrain
    ImageHandle sky = clear_depth_pass(
        g, "shafts_no_terrain_depth",
        g.create_image({"shafts_no_depth", VK_FORMAT_D32_SFLOAT, ImageExtent::relative()}), 0.f);
    si.ray_end = shafts_ray_end_pass(g, sky);
    si.depth = sky;
    si.shadow_map =
        clear_depth_pass(g, "shafts_no_terrain_shadow", g.create_image(shadow_map_desc(1)), 1.f);
  }
  auto polygons = std::make_shared<const std::vector<SlicePolygon>>(
      method.slices ? shaft_slice_polygons(spec, slicing) : std::vector<SlicePolygon>{});
  out.coverage = method.slices ? slicing.coverage : 0;
  out.fill = shaft_fill(*polygons, slicing.count);
  out.slices = slicing.count;
  ShaftResult r;
  if (std::string problem = shaft_scale_problem(spec); !problem.empty())
    throw std::invalid_argument("shafts_pass: " + problem);
  // The shielded sum's format, for the methods that have one.
  const VkFormat sum_format =
      method.fp32_sum ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R16G16B16A16_SFLOAT;
  if (spec.shaft_scale < 1.0) {  // a method that takes it (shaft_scale_problem)
    r = shafts_subtract_reduced_pass(g, si, in.hdr, out.stats, sum_format, float(spec.shaft_scale),
                                     polygons);
    out.hdr = r.hdr;
    out.stats = r.stats;
    return out;
  }
  if (shafts_cull_applies(spec) && !polygons->empty()) {
    // Only the fragments that may be shadowed are shaded (passes/shafts_cull.h).
    ShadowMinMaps min_maps;
    if (in.shadow_min1 && in.shadow_min2) {
      min_maps = {*in.shadow_min1, *in.shadow_min2};
    } else {
      const uint32_t size = g.image(si.shadow_map).desc.extent.width;
      min_maps = shadow_min_maps_pass(g, si.shadow_map,
                                      {g.create_image(shadow_min_map_desc(1, size)),
                                       g.create_image(shadow_min_map_desc(2, size))});
    }
    si.cull_mask =
        shafts_cull_pass(g, slicing, si.ray_end, si.shadow_map, min_maps, si.cloud_attenuation,
                         spec.width, spec.height, si.variant.interleaved);
    si.stencil_step = shafts_cull_stencil_step(slicing.count);
    si.variant.cull_mask = true;
  }
  switch (method.passes) {
    case ShaftPasses::ShieldedSum:
      r = shafts_subtract_pass(g, si, in.hdr, out.stats, sum_format, polygons);
      break;
    case ShaftPasses::InPlace:
      r = shafts_clamp_pass(g, shafts_subtract_inplace_pass(g, si, in.hdr, polygons), out.stats);
      break;
    case ShaftPasses::FullVolume:
      r = shafts_fullvolume_pass(g, si, in.dome, in.hdr, out.stats, polygons);
      break;
    case ShaftPasses::RayMarch:
      r = shafts_raymarch_pass(g, si, in.cloud_density, in.hdr, out.stats,
                               spec.shaft_reference_steps);
      break;
    case ShaftPasses::Froxel:
      r = shafts_froxel_pass(g, si, in.cloud_density, froxel_grid(spec, slicing), in.hdr,
                             out.stats);
      break;
    case ShaftPasses::Epipolar:
      r = shafts_epipolar_pass(g, si, in.cloud_density, epipolar_layout(spec, slicing), in.hdr,
                               out.stats, in.shadow_minmax);
      break;
    case ShaftPasses::None:
      throw std::logic_error("shafts_pass: method none");
  }
  out.hdr = r.hdr;
  out.stats = r.stats;
  return out;
}

}  // namespace shafts
