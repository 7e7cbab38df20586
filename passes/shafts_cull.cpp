#include "passes/shafts_cull.h"

#include <stdexcept>

#include "engine/scene/shaft_methods.h"
#include "engine/vk/pass_builder.h"
#include "engine/vk/pipelines.h"
#include "glsl/shared_types.h"

namespace shafts {

ImageDesc shafts_cull_mask_desc() {
  return {"shafts_cull_mask", VK_FORMAT_D32_SFLOAT_S8_UINT, ImageExtent::relative()};
}

uint32_t shafts_cull_stencil_step(uint32_t slice_count) {
  return slice_count <= 256 ? 1u : (slice_count + 255) / 256;
}

namespace {

uint32_t blocks(uint32_t texels) {
  return (texels + SHAFTS_CULL_MIN_BLOCK - 1) / SHAFTS_CULL_MIN_BLOCK;
}

ImageHandle min_map_pass(Graph& g, const char* name, ImageHandle source, Access access,
                         ImageHandle into) {
  ImageHandle out = into;
  ComputePass(g, name, "shafts_cull_min.comp")
      .sampled(source, access, Sampler::Nearest)
      .storage(out, Access::StorageWriteCompute)
      .dispatch_over(out);
  return out;
}

}  // namespace

bool shafts_cull_applies(const FrameSpec& spec) {
  return spec.has_shafts() && shaft_method_traits(spec.shaft_method).cull_mask && spec.shaft_cull &&
         spec.shaft_scale >= 1.0;
}

ImageDesc shadow_min_map_desc(int level, uint32_t shadow_map_size) {
  const uint32_t size = level == 1 ? blocks(shadow_map_size) : blocks(blocks(shadow_map_size));
  return {level == 1 ? "shafts_cull_min1" : "shafts_cull_min2", VK_FORMAT_R32_SFLOAT,
          ImageExtent::absolute(size, size)};
}

ShadowMinMaps shadow_min_maps_pass(Graph& g, ImageHandle shadow_map, ShadowMinMaps into) {
  ShadowMinMaps out;
  out.min1 =
      min_map_pass(g, "shafts_cull_min1", shadow_map, Access::DepthSampledCompute, into.min1);
  out.min2 = min_map_pass(g, "shafts_cull_min2", out.min1, Access::SampledCompute, into.min2);
  return out;
}

ImageHandle shafts_cull_pass(Graph& g, const ShaftSlicing& slicing, ImageHandle ray_end,
                             ImageHandle shadow_map, ShadowMinMaps min_maps,
                             std::optional<ImageHandle> cloud_attenuation, uint32_t width,
                             uint32_t height, bool interleaved) {
  if (slicing.quadratic || slicing.count == 0)
    throw std::logic_error("shafts_cull_pass: the cull mask is for the subtract methods' slabs");
  const ImageHandle min1 = min_maps.min1, min2 = min_maps.min2;

  gpu::ShaftCullPush push{};
  push.bound_min = float(slicing.bound_min);
  push.slab = float((slicing.bound_max - slicing.bound_min) / slicing.count);
  push.slice_count = slicing.count;
  push.stencil_step = shafts_cull_stencil_step(slicing.count);
  push.slice_offsets =
      interleaved ? SHAFTS_SLICE_OFFSETS_INTERLEAVED : SHAFTS_SLICE_OFFSETS_MIDPOINT;

  const uint32_t tiles_x = (width + SHAFTS_CULL_TILE - 1) / SHAFTS_CULL_TILE;
  const uint32_t tiles_y = (height + SHAFTS_CULL_TILE - 1) / SHAFTS_CULL_TILE;
  ImageHandle ranges = g.create_image(
      {"shafts_cull_ranges", VK_FORMAT_R32G32_UINT, ImageExtent::absolute(tiles_x, tiles_y)});
  ComputePass r(g, "shafts_cull_ranges",
                cloud_attenuation ? "shafts_cull_ranges_clouds.comp" : "shafts_cull_ranges.comp");
  r.uniforms()
      .sampled(ray_end, Access::SampledCompute, Sampler::Nearest)
      .sampled(shadow_map, Access::DepthSampledCompute, Sampler::Nearest)
      .sampled(min1, Access::SampledCompute, Sampler::Nearest)
      .sampled(min2, Access::SampledCompute, Sampler::Nearest)
      .storage(ranges, Access::StorageWriteCompute);
  if (cloud_attenuation) r.sampled(*cloud_attenuation, Access::SampledCompute, Sampler::Nearest);
  r.push(push).dispatch_over(ranges);

  PassBuilder m(g, "shafts_cull_mask", PassType::Graphics);
  m.uniforms(VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(ray_end, Access::SampledFragment, Sampler::Nearest)
      .sampled(ranges, Access::SampledFragment, Sampler::Nearest)
      .sampled(shadow_map, Access::DepthSampledFragment, Sampler::Nearest);
  ClearValue clear;
  clear.depth = 0.f;  // overwritten everywhere by the full-screen triangle
  ImageHandle mask =
      m.attach(g.create_image(shafts_cull_mask_desc()), Access::DepthStencilAttachmentWrite, clear);
  m.record([push](PassContext& ctx, const PassBindings& bind) {
    const bool stencil = ctx.device.shader_stencil_export;
    const char* name = stencil ? "shafts_cull_mask" : "shafts_cull_mask_depth";
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = stencil ? "shafts_cull_mask.frag" : "shafts_cull_mask_depth.frag";
      desc.bindings = bind.layout();
      desc.push_constant_size = sizeof(gpu::ShaftCullPush);
      desc.depth_format = VK_FORMAT_D32_SFLOAT_S8_UINT;
      desc.depth_test = desc.depth_write = true;  // writes need the test on
      desc.depth_compare = VK_COMPARE_OP_ALWAYS;
      desc.stencil_test = stencil;
      desc.stencil_compare = VK_COMPARE_OP_ALWAYS;
      desc.stencil_pass = VK_STENCIL_OP_REPLACE;  // with the shader's exported value
      desc.stencil_write_mask = 0xff;
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof(push), &push);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return mask;
}

}  // namespace shafts
