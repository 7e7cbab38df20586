#include "passes/shadow_map.h"

#include "engine/vk/pass_builder.h"
#include "passes/terrain.h"

namespace shafts {

ImageDesc shadow_map_desc(uint32_t size) {
  return {"shadow_map", VK_FORMAT_D32_SFLOAT, ImageExtent::absolute(size, size)};
}

ImageHandle shadow_map_pass(Graph& g, ImageHandle shadow_map, const ShadowFit& fit,
                            const TerrainMesh& terrain) {
  PassBuilder b(g, "shadow_map", PassType::Graphics);
  gpu::ShadowMapPush push{};
  push.light_from_anchor = glm::mat4(fit.light_from_anchor);
  push.anchor = glm::vec3(fit.anchor);  // exact: the fit's anchor is a float vec3
  ClearValue clear;
  clear.depth = 1.f;  // ordinary depth: 0 nearest the sun, cleared to the far end
  ImageHandle out = b.attach(shadow_map, Access::DepthAttachmentWrite, clear);
  b.read(terrain.vertices, Access::VertexBufferRead).read(terrain.indices, Access::IndexBufferRead);
  b.record([mesh = TerrainMesh{terrain.vertices, terrain.indices, terrain.index_count, {}}, push](
               PassContext& ctx, const PassBindings& bind) {
    const Pipeline& pipe = ctx.pipeline("shadow_map", [&](Device& d) {
      GraphicsPipelineDesc desc = terrain_pipeline_desc("shadow_map");
      desc.vertex_shader = "shadow_map.vert";
      desc.fragment_shader = nullptr;  // depth only
      desc.bindings = bind.layout();
      desc.push_constant_size = sizeof(gpu::ShadowMapPush);
      desc.color_formats = {};
      desc.depth_format = VK_FORMAT_D32_SFLOAT;
      desc.depth_test = desc.depth_write = true;
      desc.depth_compare = VK_COMPARE_OP_LESS_OR_EQUAL;
      // Casters beyond the fitted depth range still write (clamped), and a
      // slope-scaled bias absorbs the rounding of the terrain shader's
      // receiver plane (glsl/terrain.frag): 1.0 and 1.5 agree with the exact
      // ray test alike, 0.5 and below less (tests/surface_shadow_test.cpp).
      desc.depth_clamp = true;
      desc.depth_bias = true;
      desc.depth_bias_constant = 1.0f;
      desc.depth_bias_slope = 1.5f;
      desc.cull = VK_CULL_MODE_NONE;
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    vkCmdPushConstants(ctx.cmd, pipe.layout, pipe.push_constant_stages, 0, sizeof(push), &push);
    draw_terrain(ctx, mesh);
  });
  return out;
}

}  // namespace shafts
