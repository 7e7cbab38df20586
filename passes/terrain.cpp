#include "passes/terrain.h"

#include "engine/vk/pass_builder.h"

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
                            const ScatterVolume& volume, ImageHandle hdr, ImageHandle depth,
                            const TerrainBuffers* terrain,
                            std::optional<ImageHandle> cloud_attenuation) {
  PassBuilder b(g, "terrain", PassType::Graphics);
  b.uniforms(VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(gsun_table, Access::SampledFragment, Sampler::Linear)
      .sampled(shadow_map, Access::DepthSampledFragment, Sampler::ShadowCompareNearest)
      .sampled(volume.rayleigh, Access::SampledFragment, Sampler::Linear)
      .sampled(volume.mie, Access::SampledFragment, Sampler::Linear)
      .sampled(volume.extinction, Access::SampledFragment, Sampler::Linear);
  if (cloud_attenuation)  // G_p on the surface
    b.sampled(*cloud_attenuation, Access::SampledFragment, Sampler::Linear);
  const bool clouds = cloud_attenuation.has_value();
  const char* name = clouds ? "terrain_clouds" : "terrain";
  TerrainOutputs out;
  out.hdr = b.attach(hdr, Access::ColorAttachmentWrite);
  ClearValue far;
  far.depth = 0.f;  // reverse-Z
  out.depth = b.attach(depth, Access::DepthAttachmentWrite, far);
  VkFormat depth_format = g.image(depth).desc.format;
  b.record([terrain, depth_format, clouds, name](PassContext& ctx, const PassBindings& bind) {
    if (!terrain) return;
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc = terrain_pipeline_desc(name);
      desc.vertex_shader = "terrain.vert";
      desc.fragment_shader = clouds ? "terrain_clouds.frag" : "terrain.frag";
      desc.bindings = bind.layout();
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT};
      desc.depth_format = depth_format;
      desc.depth_test = desc.depth_write = true;
      desc.depth_compare = VK_COMPARE_OP_GREATER;  // reverse-Z
      desc.cull = VK_CULL_MODE_BACK_BIT;
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    draw_terrain(ctx.cmd, *terrain);
  });
  return out;
}

}  // namespace shafts
