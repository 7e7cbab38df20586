#include "passes/shafts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

#include "engine/core/numerics.h"
#include "engine/scene/shadow_fit.h"
#include "engine/vk/record.h"
#include "passes/clouds.h"
#include "passes/raymarch.h"
#include "passes/shadow_map.h"
#include "passes/shafts_fullvolume.h"
#include "passes/shafts_subtract.h"

namespace shafts {
void set_shaft_uniforms(const FrameSpec& spec, gpu::FrameUniforms& u) {
  if (!spec.has_shafts()) return;
  const ShaftSlicing s = shaft_slicing(spec);
  u.shaft_normal = glm::vec3(s.normal);
  u.shaft_spacing = float(s.spacing);
  u.shaft_rho_r = float(s.rho_r);
  u.shaft_rho_m = float(s.rho_m);
  u.shaft_density =
      spec.shaft_density == ShaftDensity::Local ? SHAFTS_DENSITY_LOCAL : SHAFTS_DENSITY_CONSTANT;
  u.shaft_view_attenuation =
      spec.shaft_view_attenuation ? SHAFTS_VIEW_ATTENUATION_ON : SHAFTS_VIEW_ATTENUATION_OFF;
  if (spec.has_terrain()) {
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const glm::vec3& p : spec.scene->terrain->mesh.positions) {
      lo = glm::min(lo, glm::dvec3(p));
      hi = glm::max(hi, glm::dvec3(p));
    }
    u.shaft_occluder_min = glm::vec3(lo - spec.camera.position);
    u.shaft_occluder_max = glm::vec3(hi - spec.camera.position);
    u.shaft_occluder = SHAFTS_OCCLUDER_TERRAIN;
  }
}

// --- Graph -------------------------------------------------------------------

namespace {

// A graphics pass that only clears a depth image (no draws).
ImageHandle clear_depth_pass(Graph& g, const char* name, ImageHandle image, float value) {
  PassId p = g.add_pass(name, PassType::Graphics);
  ClearValue clear;
  clear.depth = value;
  return g.write(p, image, Access::DepthAttachmentWrite, clear);
}

using SlicePush = gpu::SlicePush;  // glsl/shared_types.h, as the shaders read it
static_assert(kMaxSliceVertices == SHAFTS_MAX_SLICE_VERTICES);

}  // namespace

void read_slice_inputs(Graph& g, PassId p, const SliceInputs& in) {
  g.read(p, in.gsun_table, Access::SampledFragment);
  g.read(p, in.shadow_map, Access::DepthSampledFragment);
  g.read(p, in.ray_end, Access::SampledFragment);
  if (in.cloud_attenuation) g.read(p, *in.cloud_attenuation, Access::SampledFragment);
  if (in.cloud_view_moments) g.read(p, *in.cloud_view_moments, Access::SampledFragment);
}

const Pipeline& slice_pipeline(PassContext& ctx, const char* fragment, bool clouds, VkFormat format,
                               Blend blend) {
  std::string name = std::string(fragment) + (clouds ? "_clouds" : "") + "|" +
                     std::to_string(int(format)) + "|" + std::to_string(int(blend));
  return ctx.pipeline(name, [&](Device& d) {
    GraphicsPipelineDesc desc;
    desc.name = name;
    desc.vertex_shader = "shafts_slice.vert";
    std::string frag = std::string(fragment) + (clouds ? "_clouds.frag" : ".frag");
    desc.fragment_shader = frag.c_str();
    desc.bindings = {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT},
                     {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
                     {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
                     {3, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT}};
    if (clouds)  // G_p and the clouds' view moments
      for (uint32_t b : {4u, 5u})
        desc.bindings.push_back(
            {b, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT});
    desc.push_constant_size = sizeof(SlicePush);
    desc.color_formats = {format};
    desc.blend = blend;
    return create_graphics_pipeline(d, desc);
  });
}

void draw_slices(PassContext& ctx, const Pipeline& pipe, const SliceInputs& in,
                 const std::vector<SlicePolygon>& polygons) {
  vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe.pipeline);
  DescriptorWriter w;
  w.uniform(0, ctx.uniforms)
      .sampled(1, ctx.image(in.gsun_table).view, ctx.layout(in.gsun_table), ctx.device.linear_clamp)
      .sampled(2, ctx.image(in.shadow_map).view, ctx.layout(in.shadow_map),
               ctx.device.shadow_compare)
      .sampled(3, ctx.image(in.ray_end).view, ctx.layout(in.ray_end), ctx.device.nearest_clamp);
  if (in.cloud_attenuation)
    w.sampled(4, ctx.image(*in.cloud_attenuation).view, ctx.layout(*in.cloud_attenuation),
              ctx.device.linear_clamp);
  if (in.cloud_view_moments)
    w.sampled(5, ctx.image(*in.cloud_view_moments).view, ctx.layout(*in.cloud_view_moments),
              ctx.device.nearest_clamp);
  w.push(ctx.device, ctx.cmd, pipe);
  for (const SlicePolygon& p : polygons) {
    SlicePush push{};
    for (size_t i = 0; i < p.ndc.size() && i < kMaxSliceVertices; ++i)
      push.polygon[i] = glm::vec2(p.ndc[i]);
    push.plane_distance = float(p.d);
    push.vertex_count = uint32_t(p.ndc.size());
    push.thickness = float(p.thickness);
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof(push), &push);
    vkCmdDraw(ctx.cmd, uint32_t(3 * (p.ndc.size() - 2)), 1, 0, 0);
  }
}

ShaftResult shafts_clamp_pass(Graph& g, ImageHandle hdr, ImageHandle stats) {
  PassId p = g.add_pass("shafts_clamp", PassType::Compute);
  ImageHandle out = g.write(p, hdr, Access::StorageReadWriteCompute);
  ImageHandle st = g.write(p, stats, Access::StorageWriteCompute);
  g.set_record(p, [out, st](PassContext& ctx) {
    const Pipeline& pipe = ctx.pipeline("shafts_clamp", [](Device& d) {
      return create_compute_pipeline(
          d, "shafts_clamp", "shafts_clamp.comp",
          {{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT},
           {1, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}},
          0);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe.pipeline);
    DescriptorWriter()
        .storage(0, ctx.image(out).view)
        .storage(1, ctx.image(st).view)
        .push(ctx.device, ctx.cmd, pipe);
    const VkExtent3D e = ctx.image(out).extent;
    vkCmdDispatch(ctx.cmd, (e.width + 7) / 8, (e.height + 7) / 8, 1);
  });
  return {out, st};
}

ImageDesc shaft_ray_end_desc() {
  return {"shafts_ray_end", VK_FORMAT_R32G32_SFLOAT, ImageExtent::relative()};
}

ImageHandle shafts_ray_end_pass(Graph& g, ImageHandle depth) {
  PassId p = g.add_pass("shafts_ray_end", PassType::Compute);
  g.read(p, depth, Access::DepthSampledCompute);
  ImageHandle out = g.write(p, g.create_image(shaft_ray_end_desc()), Access::StorageWriteCompute);
  g.set_record(p, [depth, out](PassContext& ctx) {
    const Pipeline& pipe = ctx.pipeline("shafts_ray_end", [](Device& d) {
      return create_compute_pipeline(
          d, "shafts_ray_end", "shafts_ray_end.comp",
          {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT},
           {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_COMPUTE_BIT},
           {2, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT}},
          0);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe.pipeline);
    DescriptorWriter()
        .uniform(0, ctx.uniforms)
        .sampled(1, ctx.image(depth).view, ctx.layout(depth), ctx.device.nearest_clamp)
        .storage(2, ctx.image(out).view)
        .push(ctx.device, ctx.cmd, pipe);
    const VkExtent3D e = ctx.image(out).extent;
    vkCmdDispatch(ctx.cmd, (e.width + 7) / 8, (e.height + 7) / 8, 1);
  });
  return out;
}

ShaftOutputs shafts_pass(Graph& g, const FrameSpec& spec, const ShaftInputs& in) {
  if (!spec.has_shafts()) throw std::logic_error("shafts_pass: the frame has no shafts");
  const ShaftSlicing slicing = shaft_slicing(spec);
  ShaftOutputs out;
  out.stats = g.create_image({"shaft_stats", VK_FORMAT_R32_SFLOAT,
                              ImageExtent::absolute((spec.width + 7) / 8, (spec.height + 7) / 8)});
  SliceInputs si;
  si.gsun_table = in.gsun_table;
  si.cloud_attenuation = in.cloud_attenuation;
  si.cloud_view_moments = in.cloud_view_moments;
  if (si.cloud_attenuation.has_value() != si.cloud_view_moments.has_value() &&
      spec.shaft_method != ShaftMethod::RayMarch)
    throw std::logic_error("shafts_pass: clouds without their view moments");
  if (in.ray_end && in.shadow_map) {
    si.ray_end = *in.ray_end;
    si.shadow_map = *in.shadow_map;
  } else {  // clouds without terrain: every ray reaches the sky, nothing is shadowed by terrain
    ImageHandle sky = clear_depth_pass(
        g, "shafts_no_terrain_depth",
        g.create_image({"shafts_no_depth", VK_FORMAT_D32_SFLOAT, ImageExtent::relative()}), 0.f);
    si.ray_end = shafts_ray_end_pass(g, sky);
    si.shadow_map =
        clear_depth_pass(g, "shafts_no_terrain_shadow", g.create_image(shadow_map_desc(1)), 1.f);
  }
  auto polygons = std::make_shared<const std::vector<SlicePolygon>>(
      spec.shaft_method == ShaftMethod::RayMarch ? std::vector<SlicePolygon>{}
                                                 : shaft_slice_polygons(spec, slicing));
  out.coverage = slicing.coverage;
  out.fill = shaft_fill(*polygons, slicing.count);
  out.slices = slicing.count;
  ShaftResult r;
  switch (spec.shaft_method) {
    case ShaftMethod::Subtract:
      r = shafts_subtract_pass(g, si, in.hdr, out.stats, VK_FORMAT_R16G16B16A16_SFLOAT, polygons);
      break;
    case ShaftMethod::Subtract32:
      r = shafts_subtract_pass(g, si, in.hdr, out.stats, VK_FORMAT_R32G32B32A32_SFLOAT, polygons);
      break;
    case ShaftMethod::SubtractInPlace:
      r = shafts_clamp_pass(g, shafts_subtract_inplace_pass(g, si, in.hdr, polygons), out.stats);
      break;
    case ShaftMethod::FullVolume:
      r = shafts_fullvolume_pass(g, si, in.dome, in.hdr, out.stats, polygons);
      break;
    case ShaftMethod::RayMarch:
      r = shafts_raymarch_pass(g, si, in.cloud_density, in.hdr, out.stats,
                               spec.shaft_reference_steps);
      out.coverage = 0;
      break;
    case ShaftMethod::None:
      throw std::logic_error("shafts_pass: method none");
  }
  out.hdr = r.hdr;
  out.stats = r.stats;
  return out;
}

}  // namespace shafts
