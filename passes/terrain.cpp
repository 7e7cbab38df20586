#include "passes/terrain.h"

#include <algorithm>
#include <cmath>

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

TerrainMesh terrain_import(Graph& g, const Terrain& terrain) {
  const TriangleMesh& m = terrain.mesh;
  TerrainMesh t;
  t.vertices = g.import_buffer("terrain_vertices", m.positions.size() * 6 * sizeof(float));
  t.indices = g.import_buffer("terrain_indices", m.indices.size() * sizeof(uint32_t));
  t.index_count = uint32_t(m.indices.size());
  t.chunks = terrain.chunks;
  return t;
}

std::vector<float> terrain_vertex_data(const TriangleMesh& m) {
  std::vector<float> interleaved;
  interleaved.reserve(m.positions.size() * 6);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const glm::vec3& p = m.positions[i];
    const glm::vec3& n = m.normals[i];
    interleaved.insert(interleaved.end(), {p.x, p.y, p.z, n.x, n.y, n.z});
  }
  return interleaved;
}

namespace {

void bind_terrain(PassContext& ctx, const TerrainMesh& t) {
  VkDeviceSize offset = 0;
  vkCmdBindVertexBuffers(ctx.cmd, 0, 1, &ctx.buffer(t.vertices).buffer, &offset);
  vkCmdBindIndexBuffer(ctx.cmd, ctx.buffer(t.indices).buffer, 0, VK_INDEX_TYPE_UINT32);
}

}  // namespace

void draw_terrain(PassContext& ctx, const TerrainMesh& t) {
  bind_terrain(ctx, t);
  vkCmdDrawIndexed(ctx.cmd, t.index_count, 1, 0, 0, 0);
}

std::optional<TerrainCamera> terrain_camera(const FrameSpec& spec) {
  if (spec.projection != Projection::Perspective) return std::nullopt;
  return TerrainCamera{view_projection(spec), spec.camera.position};
}

std::vector<uint32_t> terrain_chunks_to_draw(const std::vector<TerrainChunk>& chunks,
                                             const std::optional<TerrainCamera>& camera) {
  std::vector<uint32_t> out;
  std::vector<double> distance;
  for (uint32_t i = 0; i < chunks.size(); ++i) {
    const Box3& b = chunks[i].bounds;
    if (!(b.lo.x <= b.hi.x)) continue;  // empty
    if (!camera) {
      out.push_back(i);
      continue;
    }
    const glm::dvec3 lo = b.lo - camera->position, hi = b.hi - camera->position;
    // Outside when every corner is beyond the same plane of clip space
    // (x = +-w, y = +-w, and w = 0 behind the camera; the reverse-Z
    // projection has no far plane).
    int beyond[5] = {0, 0, 0, 0, 0};
    for (int k = 0; k < 8; ++k) {
      const glm::dvec4 c =
          camera->view_proj *
          glm::dvec4((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z, 1.0);
      beyond[0] += c.x > c.w;
      beyond[1] += c.x < -c.w;
      beyond[2] += c.y > c.w;
      beyond[3] += c.y < -c.w;
      beyond[4] += c.w <= 0.0;
    }
    if (std::any_of(std::begin(beyond), std::end(beyond), [](int n) { return n == 8; })) continue;
    out.push_back(i);
    distance.push_back(glm::length(0.5 * (lo + hi)));
  }
  if (camera) {
    // Nearest first, so that the early depth test rejects what nearer
    // chunks hide.
    std::vector<uint32_t> order(out.size());
    for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return distance[a] < distance[b]; });
    std::vector<uint32_t> sorted;
    for (uint32_t i : order) sorted.push_back(out[i]);
    out = std::move(sorted);
  }
  return out;
}

TerrainOutputs terrain_pass(Graph& g, ImageHandle gsun_table, ImageHandle shadow_map,
                            const ScatterVolume& volume, ImageHandle hdr, ImageHandle depth,
                            const TerrainMesh& terrain,
                            std::optional<ImageHandle> cloud_attenuation,
                            const std::optional<TerrainCamera>& camera) {
  // The surface buffers (glsl/terrain_gbuffer.frag): fp32, so that the
  // shading reads exactly what the triangle gave.
  //
  // Two passes rather than one forward pass: valley's ~0.7 M rasterised
  // fragments (640x480) would each run the full shader, where this way the
  // rasteriser writes 32 bytes per fragment and the shading runs once on
  // the ~0.16 M visible pixels' blocks (on lavapipe 0.73-0.87x the frame's
  // wall time of the forward pass, valley without shafts).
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
    // Only the chunks the camera may see, nearest first (this frame's camera;
    // the shadow map draws them all, draw_terrain).
    b.read(terrain.vertices, Access::VertexBufferRead)
        .read(terrain.indices, Access::IndexBufferRead);
    std::vector<TerrainChunk> draw;
    for (uint32_t i : terrain_chunks_to_draw(terrain.chunks, camera))
      draw.push_back(terrain.chunks[i]);
    if (terrain.chunks.empty()) draw.push_back({0, terrain.index_count, {}});
    b.record([mesh = TerrainMesh{terrain.vertices, terrain.indices, terrain.index_count, {}},
              depth_format, draw](PassContext& ctx, const PassBindings& bind) {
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
      bind_terrain(ctx, mesh);
      for (const TerrainChunk& c : draw)
        vkCmdDrawIndexed(ctx.cmd, c.index_count, 1, c.first_index, 0, 0);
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
  b.record([depth_format, clouds, name](PassContext& ctx, const PassBindings& bind) {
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
