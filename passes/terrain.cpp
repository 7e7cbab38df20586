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
  // The surface buffers (glsl/terrain_gbuffer.frag): fp32, so that the
  // shading reads exactly what the triangle gave.
  //
  // Measured (valley none, 640x480, loaded 2-core lavapipe, 3 alternated
  // bench runs, medians): the forward pass (one shader rasterising and
  // shading) 70.8 / 71.3 / 76.9 ms GPU, frame wall 115.7 / 116.3 / 122.2;
  // these two passes 16.2 + 17.7 / 23.5 + 25.7 / 24.5 + 25.6 (the first
  // also takes the scattering volume's compute work, which lavapipe's
  // timestamps put into the next interval), frame wall 84.6 / 100.8 / 105.5.
  // The terrain's ~0.7 M rasterised fragments ran the full shader before;
  // now its rasteriser writes 32 bytes per fragment and the shading runs on
  // the ~0.16 M visible pixels' blocks. Images byte-identical (valley,
  // cumulus, noon; every method; fisheye; 1000^2 and 1024^2 shadow maps).
  auto surface_image = [&](const char* name) {
    return g.create_image({name, VK_FORMAT_R32G32B32A32_SFLOAT, ImageExtent::relative()});
  };
  ImageHandle surface = surface_image("terrain_surface");
  ImageHandle face = surface_image("terrain_face");
  VkFormat depth_format = g.image(depth).desc.format;
  TerrainOutputs out;
  {
    PassBuilder b(g, "terrain", PassType::Graphics);
    b.uniforms(VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT);
    surface = b.attach(surface, Access::ColorAttachmentWrite);
    face = b.attach(face, Access::ColorAttachmentWrite);
    ClearValue far;
    far.depth = 0.f;  // reverse-Z
    out.depth = b.attach(depth, Access::DepthAttachmentWrite, far);
    b.record([terrain, depth_format](PassContext& ctx, const PassBindings& bind) {
      if (!terrain) return;
      const Pipeline& pipe = ctx.pipeline("terrain", [&](Device& d) {
        GraphicsPipelineDesc desc = terrain_pipeline_desc("terrain");
        desc.vertex_shader = "terrain.vert";
        desc.fragment_shader = "terrain_gbuffer.frag";
        desc.bindings = bind.layout();
        desc.color_formats = {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT};
        desc.depth_format = depth_format;
        desc.depth_test = desc.depth_write = true;
        desc.depth_compare = VK_COMPARE_OP_GREATER;  // reverse-Z
        desc.cull = VK_CULL_MODE_BACK_BIT;
        return create_graphics_pipeline(d, desc);
      });
      bind.push(ctx, pipe);
      draw_terrain(ctx.cmd, *terrain);
    });
  }

  PassBuilder b(g, "terrain_shade", PassType::Graphics);
  b.uniforms(VK_SHADER_STAGE_FRAGMENT_BIT)
      .sampled(gsun_table, Access::SampledFragment, Sampler::Linear)
      .sampled(shadow_map, Access::DepthSampledFragment, Sampler::ShadowCompareNearest)
      .sampled(volume.rayleigh, Access::SampledFragment, Sampler::Linear)
      .sampled(volume.mie, Access::SampledFragment, Sampler::Linear)
      .sampled(volume.extinction, Access::SampledFragment, Sampler::Linear)
      .sampled(surface, Access::SampledFragment, Sampler::Nearest)
      .sampled(face, Access::SampledFragment, Sampler::Nearest);
  if (cloud_attenuation)  // G_p on the surface
    b.sampled(*cloud_attenuation, Access::SampledFragment, Sampler::Linear);
  const bool clouds = cloud_attenuation.has_value();
  const char* name = clouds ? "terrain_shade_clouds" : "terrain_shade";
  // Only where the terrain is: the full-screen triangle's depth (0, the far
  // plane) is less than the terrain's, so the early depth test leaves out
  // the sky's pixels in whole blocks.
  b.attach_read(out.depth, Access::DepthAttachmentRead);
  out.hdr = b.attach(hdr, Access::ColorAttachmentWrite);
  b.record([terrain, depth_format, clouds, name](PassContext& ctx, const PassBindings& bind) {
    if (!terrain) return;
    const Pipeline& pipe = ctx.pipeline(name, [&](Device& d) {
      GraphicsPipelineDesc desc;
      desc.name = name;
      desc.vertex_shader = "fullscreen.vert";
      desc.fragment_shader = clouds ? "terrain_clouds.frag" : "terrain.frag";
      desc.bindings = bind.layout();
      desc.color_formats = {VK_FORMAT_R16G16B16A16_SFLOAT};
      desc.depth_format = depth_format;
      desc.depth_test = true;
      desc.depth_compare = VK_COMPARE_OP_LESS;  // reverse-Z: 0 < the terrain's depth
      return create_graphics_pipeline(d, desc);
    });
    bind.push(ctx, pipe);
    vkCmdDraw(ctx.cmd, 3, 1, 0, 0);
  });
  return out;
}

}  // namespace shafts
