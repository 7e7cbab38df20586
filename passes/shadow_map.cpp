#include "passes/shadow_map.h"

#include "engine/vk/record.h"
#include "passes/terrain.h"

namespace shafts {

ImageDesc shadow_map_desc(uint32_t size) {
  return {"shadow_map", VK_FORMAT_D32_SFLOAT, ImageExtent::absolute(size, size)};
}

ImageHandle shadow_map_pass(Graph& g, ImageHandle shadow_map, const TerrainBuffers* terrain) {
  PassId p = g.add_pass("shadow_map", PassType::Graphics);
  ClearValue clear;
  clear.depth = 1.f;  // ordinary depth: 0 nearest the sun, cleared to the far end
  ImageHandle out = g.write(p, shadow_map, Access::DepthAttachmentWrite, clear);
  g.set_record(p, [terrain](PassContext& ctx) {
    if (!terrain) return;
    const Pipeline& pipe = ctx.pipeline("shadow_map", [](Device& d) {
      GraphicsPipelineDesc desc = terrain_pipeline_desc("shadow_map");
      desc.vertex_shader = "shadow_map.vert";
      desc.fragment_shader = nullptr;  // depth only
      desc.bindings = {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_VERTEX_BIT}};
      desc.color_formats = {};
      desc.depth_format = VK_FORMAT_D32_SFLOAT;
      desc.depth_test = desc.depth_write = true;
      desc.depth_compare = VK_COMPARE_OP_LESS_OR_EQUAL;
      // Casters beyond the fitted depth range still write (clamped), and a
      // slope-scaled bias keeps lit slopes from shadowing themselves.
      desc.depth_clamp = true;
      desc.depth_bias = true;
      desc.depth_bias_constant = 1.0f;
      desc.depth_bias_slope = 1.5f;
      desc.cull = VK_CULL_MODE_NONE;
      return create_graphics_pipeline(d, desc);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe.pipeline);
    DescriptorWriter().uniform(0, ctx.uniforms).push(ctx.device, ctx.cmd, pipe);
    draw_terrain(ctx.cmd, *terrain);
  });
  return out;
}

}  // namespace shafts
