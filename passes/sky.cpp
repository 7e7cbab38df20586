#include "passes/sky.h"

#include "engine/vk/record.h"
#include "glsl/shared_types.h"

namespace shafts {

ImageDesc sky_dome_desc(const char* name) {
  return {name, VK_FORMAT_R16G16B16A16_SFLOAT,
          ImageExtent::absolute(SHAFTS_DOME_WIDTH, SHAFTS_DOME_HEIGHT)};
}

SkyDome sky_integrate_pass(Graph& g, ImageHandle gsun_table, SkyDome dome) {
  PassId p = g.add_pass("sky_integrate", PassType::Graphics);
  g.read(p, gsun_table, Access::SampledFragment);
  SkyDome out;
  out.rayleigh = g.write(p, dome.rayleigh, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  out.mie = g.write(p, dome.mie, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  g.set_record(p, [gsun_table](PassContext& ctx) {
    const Pipeline& pipe = ctx.pipeline("sky_integrate", [](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = "sky_integrate";
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = "sky_integrate.frag";
      desc.bindings = {
          {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT},
          {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT}};
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT};
      return create_graphics_pipeline(d, desc);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe.pipeline);
    DescriptorWriter()
        .uniform(0, ctx.uniforms)
        .sampled(1, ctx.image(gsun_table).view, ctx.layout(gsun_table), ctx.device.linear_clamp)
        .push(ctx.device, ctx.cmd, pipe);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

ImageHandle sky_pass(Graph& g, SkyDome dome, ImageHandle hdr, std::optional<ImageHandle> depth) {
  PassId p = g.add_pass("sky", PassType::Graphics);
  g.read(p, dome.rayleigh, Access::SampledFragment);
  g.read(p, dome.mie, Access::SampledFragment);
  ImageHandle out;
  if (depth) {
    // Geometry was drawn first into hdr: keep it, and shade only uncovered pixels.
    g.read(p, *depth, Access::DepthAttachmentRead);
    out = g.write(p, hdr, Access::ColorAttachmentBlend);
  } else {
    out = g.write(p, hdr, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  }
  bool tested = depth.has_value();
  VkFormat depth_format = depth ? g.image(*depth).desc.format : VK_FORMAT_UNDEFINED;
  g.set_record(p, [dome, tested, depth_format](PassContext& ctx) {
    const std::string name = tested ? "sky_depth_tested" : "sky";
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = "sky.frag";
      desc.bindings = {
          {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT},
          {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
          {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT}};
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT};
      if (tested) {
        desc.depth_format = depth_format;
        desc.depth_test = true;
        desc.depth_compare = VK_COMPARE_OP_EQUAL;  // reverse-Z: 0 is the cleared far plane
      }
      return create_graphics_pipeline(d, desc);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe.pipeline);
    DescriptorWriter()
        .uniform(0, ctx.uniforms)
        .sampled(1, ctx.image(dome.rayleigh).view, ctx.layout(dome.rayleigh),
                 ctx.device.linear_clamp)
        .sampled(2, ctx.image(dome.mie).view, ctx.layout(dome.mie), ctx.device.linear_clamp)
        .push(ctx.device, ctx.cmd, pipe);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

}  // namespace shafts
