#include "passes/terrain.h"

#include "engine/vk/record.h"

namespace shafts {

GraphicsPipelineDesc terrain_pipeline_desc(const char* name) {
  GraphicsPipelineDesc desc;
  desc.name = name;
  desc.vertex_stride = 6 * sizeof(float);
  desc.vertex_attributes = {{0, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                            {1, 0, VK_FORMAT_R32G32B32_SFLOAT, 3 * sizeof(float)}};
  return desc;
}

void draw_terrain(VkCommandBuffer cmd, const TerrainBuffers& t) {
  VkDeviceSize offset = 0;
  vkCmdBindVertexBuffers(cmd, 0, 1, &t.vertices.buffer, &offset);
  vkCmdBindIndexBuffer(cmd, t.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
  vkCmdDrawIndexed(cmd, t.index_count, 1, 0, 0, 0);
}

TerrainOutputs terrain_pass(Graph& g, ImageHandle gsun_table, ImageHandle shadow_map,
                            ImageHandle hdr, ImageHandle depth, const TerrainBuffers* terrain) {
  PassId p = g.add_pass("terrain", PassType::Graphics);
  g.read(p, gsun_table, Access::SampledFragment);
  g.read(p, shadow_map, Access::DepthSampledFragment);
  TerrainOutputs out;
  out.hdr = g.write(p, hdr, Access::ColorAttachmentWrite);
  ClearValue far;
  far.depth = 0.f;  // reverse-Z
  out.depth = g.write(p, depth, Access::DepthAttachmentWrite, far);
  VkFormat depth_format = g.image(depth).desc.format;
  g.set_record(p, [=](PassContext& ctx) {
    if (!terrain) return;
    const Pipeline& pipe = ctx.pipeline("terrain", [&](Device& d) {
      GraphicsPipelineDesc desc = terrain_pipeline_desc("terrain");
      desc.vertex_shader = "terrain.vert";
      desc.fragment_shader = "terrain.frag";
      desc.bindings = {
          {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
           VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT},
          {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT},
          {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT}};
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT};
      desc.depth_format = depth_format;
      desc.depth_test = desc.depth_write = true;
      desc.depth_compare = VK_COMPARE_OP_GREATER;  // reverse-Z
      desc.cull = VK_CULL_MODE_BACK_BIT;
      return create_graphics_pipeline(d, desc);
    });
    vkCmdBindPipeline(ctx.cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe.pipeline);
    DescriptorWriter()
        .uniform(0, ctx.uniforms)
        .sampled(1, ctx.image(gsun_table).view, ctx.layout(gsun_table), ctx.device.linear_clamp)
        .sampled(2, ctx.image(shadow_map).view, ctx.layout(shadow_map), ctx.device.shadow_compare)
        .push(ctx.device, ctx.cmd, pipe);
    draw_terrain(ctx.cmd, *terrain);
  });
  return out;
}

}  // namespace shafts
