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

void draw_terrain(VkCommandBuffer cmd, const TerrainBuffers& t) {
  VkDeviceSize offset = 0;
  vkCmdBindVertexBuffers(cmd, 0, 1, &t.vertices.buffer, &offset);
  vkCmdBindIndexBuffer(cmd, t.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
  vkCmdDrawIndexed(cmd, t.index_count, 1, 0, 0, 0);
}

std::vector<TerrainChunk> terrain_chunks(const TriangleMesh& mesh, std::vector<uint32_t>& indices,
                                         uint32_t cells) {
  cells = std::max(cells, 1u);
  const size_t triangles = indices.size() / 3;
  const Box3& box = mesh.bounds;
  auto cell_of = [&](double v, double lo, double hi) {
    if (!(hi > lo)) return 0u;
    double c = std::floor((v - lo) / (hi - lo) * cells);
    return uint32_t(std::clamp(c, 0.0, double(cells - 1)));
  };
  std::vector<uint32_t> cell(triangles);
  std::vector<uint32_t> count(size_t(cells) * cells, 0);
  for (size_t t = 0; t < triangles; ++t) {
    glm::dvec3 c(0.0);
    for (int k = 0; k < 3; ++k) c += glm::dvec3(mesh.positions[indices[3 * t + k]]);
    c /= 3.0;
    cell[t] = cell_of(c.z, box.lo.z, box.hi.z) * cells + cell_of(c.x, box.lo.x, box.hi.x);
    ++count[cell[t]];
  }
  std::vector<TerrainChunk> chunks;
  std::vector<uint32_t> start(count.size(), 0);
  uint32_t first = 0;
  for (size_t i = 0; i < count.size(); ++i) {
    start[i] = first;
    if (count[i]) chunks.push_back({3 * first, 3 * count[i], Box3{}});
    first += count[i];
  }
  // Stable: a cell's triangles keep the order they had.
  std::vector<uint32_t> out(triangles * 3);
  std::vector<uint32_t> next = start;
  for (size_t t = 0; t < triangles; ++t) {
    const uint32_t at = next[cell[t]]++;
    for (int k = 0; k < 3; ++k) out[3 * size_t(at) + k] = indices[3 * t + k];
  }
  out.insert(out.end(), indices.begin() + std::ptrdiff_t(triangles * 3), indices.end());
  indices = std::move(out);
  for (TerrainChunk& c : chunks)
    for (uint32_t i = c.first_index; i < c.first_index + c.index_count; ++i) {
      const glm::dvec3 p(mesh.positions[indices[i]]);
      c.bounds.lo = glm::min(c.bounds.lo, p);
      c.bounds.hi = glm::max(c.bounds.hi, p);
    }
  return chunks;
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
                            const TerrainBuffers* terrain,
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
    std::vector<uint32_t> draw;
    if (terrain) draw = terrain_chunks_to_draw(terrain->chunks, camera);
    b.record([terrain, depth_format, draw](PassContext& ctx, const PassBindings& bind) {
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
      VkDeviceSize offset = 0;
      vkCmdBindVertexBuffers(ctx.cmd, 0, 1, &terrain->vertices.buffer, &offset);
      vkCmdBindIndexBuffer(ctx.cmd, terrain->indices.buffer, 0, VK_INDEX_TYPE_UINT32);
      if (terrain->chunks.empty()) vkCmdDrawIndexed(ctx.cmd, terrain->index_count, 1, 0, 0, 0);
      for (uint32_t i : draw) {
        const TerrainChunk& c = terrain->chunks[i];
        vkCmdDrawIndexed(ctx.cmd, c.index_count, 1, c.first_index, 0, 0);
      }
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
