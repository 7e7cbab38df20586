#include "passes/sky.h"

#include "engine/vk/pass_builder.h"
#include "glsl/shared_types.h"

namespace shafts {

ImageDesc sky_dome_desc(const char* name) {
  return {name, VK_FORMAT_R16G16B16A16_SFLOAT,
          ImageExtent::absolute(SHAFTS_DOME_WIDTH, SHAFTS_DOME_HEIGHT)};
}

SkyDome sky_integrate_pass(Graph& g, ImageHandle gsun_table, SkyDome dome) {
  PassBuilder b(g, "sky_integrate", PassType::Graphics);
  b.uniforms(VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(gsun_table, Access::SampledFragment, Sampler::Linear);
  SkyDome out;
  out.rayleigh = b.attach(dome.rayleigh, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  out.mie = b.attach(dome.mie, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  b.record([](PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("sky_integrate", [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = "sky_integrate";
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = "sky_integrate.frag";
      desc.bindings = bind.layout();
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT};
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

ImageHandle sky_pass(Graph& g, SkyDome dome, ImageHandle hdr, std::optional<ImageHandle> depth) {
  PassBuilder b(g, "sky", PassType::Graphics);
  b.uniforms(VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(dome.rayleigh, Access::SampledFragment, Sampler::Linear)
      .sampled(dome.mie, Access::SampledFragment, Sampler::Linear);
  ImageHandle out;
  if (depth) {
    // Geometry was drawn first into hdr: keep it, and shade only uncovered pixels.
    b.attach_read(*depth, Access::DepthAttachmentRead);
    out = b.attach(hdr, Access::ColorAttachmentBlend);
  } else {
    out = b.attach(hdr, Access::ColorAttachmentWrite, {}, LoadOp::DontCare);
  }
  bool tested = depth.has_value();
  VkFormat depth_format = depth ? g.image(*depth).desc.format : VK_FORMAT_UNDEFINED;
  b.record([tested, depth_format](PassContext& ctx, const PassBindings& bind) {
    const std::string name = tested ? "sky_depth_tested" : "sky";
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = "sky.frag";
      desc.bindings = bind.layout();
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT};
      if (tested) {
        desc.depth_format = depth_format;
        desc.depth_test = true;
        desc.depth_compare = VK_COMPARE_OP_EQUAL;  // reverse-Z: 0 is the cleared far plane
      }
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

}  // namespace shafts
