// The terrain's chunks (engine/scene/terrain_chunks.h, passes/terrain.h) on the CPU: they partition
// the mesh's triangles, their boxes hold their vertices, and the camera's cull keeps every chunk a
// pixel of the frame sees (exact heightmap hits), nearest first; a camera no frustum bounds draws
// them all.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "engine/scene/scene.h"
#include "passes/terrain.h"
#include "tests/sample_scenes.h"

namespace shafts {
namespace {

using test::sample_scene;
using test::small;

bool holds(const Box3& b, const glm::dvec3& p, double eps) {
  return p.x >= b.lo.x - eps && p.y >= b.lo.y - eps && p.z >= b.lo.z - eps && p.x <= b.hi.x + eps &&
         p.y <= b.hi.y + eps && p.z <= b.hi.z + eps;
}

TEST(TerrainChunks, PartitionTheTrianglesAndBoxTheirVertices) {
  std::shared_ptr<const Scene> scene = sample_scene("valley");
  const TriangleMesh& mesh = scene->terrain->mesh;
  std::vector<uint32_t> indices = mesh.indices;
  std::vector<TerrainChunk> chunks = terrain_chunks(mesh, indices, kTerrainChunkCells);
  ASSERT_EQ(indices.size(), mesh.indices.size());
  ASSERT_GT(chunks.size(), 1u);
  // Contiguous runs covering the whole buffer, in order.
  uint32_t next = 0;
  for (const TerrainChunk& c : chunks) {
    EXPECT_EQ(c.first_index, next);
    EXPECT_GT(c.index_count, 0u);
    EXPECT_EQ(c.index_count % 3, 0u);
    next += c.index_count;
    for (uint32_t i = c.first_index; i < c.first_index + c.index_count; ++i)
      EXPECT_TRUE(holds(c.bounds, glm::dvec3(mesh.positions[indices[i]]), 0.0));
  }
  EXPECT_EQ(next, indices.size());
  // The same triangles (each with its winding), each once.
  auto triangles = [](const std::vector<uint32_t>& v) {
    std::multiset<std::array<uint32_t, 3>> out;
    for (size_t t = 0; t + 2 < v.size(); t += 3) out.insert({v[t], v[t + 1], v[t + 2]});
    return out;
  };
  EXPECT_EQ(triangles(indices), triangles(mesh.indices));
}

TEST(TerrainChunks, TheCameraKeepsEveryChunkItSeesNearestFirst) {
  std::shared_ptr<const Scene> scene = sample_scene("valley");
  const TriangleMesh& mesh = scene->terrain->mesh;
  ASSERT_TRUE(scene->terrain->heightmap);
  const Heightmap& hm = *scene->terrain->heightmap;
  std::vector<uint32_t> indices = mesh.indices;
  std::vector<TerrainChunk> chunks = terrain_chunks(mesh, indices, kTerrainChunkCells);
  FrameSpec s = small(scene, 160, 90);
  // The scene's camera, and turned to look down, sideways and up.
  for (glm::dvec3 forward : {s.camera.forward, glm::dvec3(0.6, -0.3, -0.74),
                             glm::dvec3(0.05, -0.99, 0.1), glm::dvec3(-0.7, 0.1, 0.7)}) {
    s.camera.forward = glm::normalize(forward);
    const glm::dvec3 world_up(0.0, 1.0, 0.0);
    s.camera.up =
        glm::normalize(world_up - glm::dot(world_up, s.camera.forward) * s.camera.forward);
    std::optional<TerrainCamera> camera = terrain_camera(s);
    ASSERT_TRUE(camera);
    std::vector<uint32_t> drawn = terrain_chunks_to_draw(chunks, camera);
    // Every pixel's hit on the terrain lies in a drawn chunk's box.
    const glm::dmat4 inv = glm::inverse(camera->view_proj);
    size_t hits = 0;
    for (uint32_t y = 0; y < s.height; ++y)
      for (uint32_t x = 0; x < s.width; ++x) {
        glm::dvec4 p = inv * glm::dvec4(2.0 * (x + 0.5) / s.width - 1.0,
                                        2.0 * (y + 0.5) / s.height - 1.0, 0.5, 1.0);
        Ray ray{s.camera.position, glm::normalize(glm::dvec3(p) / p.w)};
        std::optional<double> t = hm.intersect(ray);
        if (!t) continue;
        ++hits;
        const glm::dvec3 hit = ray.origin + *t * ray.direction;
        EXPECT_TRUE(std::any_of(drawn.begin(), drawn.end(),
                                [&](uint32_t i) { return holds(chunks[i].bounds, hit, 1e-3); }))
            << "pixel " << x << "," << y;
      }
    EXPECT_GT(hits, 0u);
    // Nearest box centre first.
    double last = 0;
    for (uint32_t i : drawn) {
      const double d =
          glm::length(0.5 * (chunks[i].bounds.lo + chunks[i].bounds.hi) - s.camera.position);
      EXPECT_GE(d, last);
      last = d;
    }
    // The cull is not a no-op: the valley's 45-degree view leaves chunks out.
    EXPECT_LT(drawn.size(), chunks.size());
  }
}

TEST(TerrainChunks, AFisheyeDrawsEveryChunkInOrder) {
  FrameSpec s = small(sample_scene("valley"), 64, 64);
  s.projection = Projection::Fisheye;
  EXPECT_FALSE(terrain_camera(s));
  const TriangleMesh& mesh = s.scene->terrain->mesh;
  std::vector<uint32_t> indices = mesh.indices;
  std::vector<TerrainChunk> chunks = terrain_chunks(mesh, indices, kTerrainChunkCells);
  std::vector<uint32_t> drawn = terrain_chunks_to_draw(chunks, terrain_camera(s));
  ASSERT_EQ(drawn.size(), chunks.size());
  for (uint32_t i = 0; i < drawn.size(); ++i) EXPECT_EQ(drawn[i], i);
}

// The loader chunks the terrain (its indices are already grouped, so
// chunking again changes nothing), and a frame refuses a terrain whose mesh
// moved without chunk_terrain: the camera's pass would cull by stale boxes.
TEST(TerrainChunks, TheLoaderMakesThemAndAFrameRefusesStaleOnes) {
  std::shared_ptr<const Scene> valley = sample_scene("valley");
  const Terrain& t = *valley->terrain;
  ASSERT_FALSE(t.chunks.empty());
  std::vector<uint32_t> again = t.mesh.indices;
  EXPECT_EQ(terrain_chunks(t.mesh, again, kTerrainChunkCells), t.chunks);
  EXPECT_EQ(again, t.mesh.indices);

  auto moved = std::make_shared<Scene>(*valley);
  for (glm::vec3& p : moved->terrain->mesh.positions) p.x += 5000.0f;
  moved->terrain->mesh.bounds = bounds_of(moved->terrain->mesh.positions);
  FrameSpec f = spec_from_scene(moved);
  EXPECT_NE(frame_spec_problem(f).find("chunk_terrain"), std::string::npos)
      << frame_spec_problem(f);
  chunk_terrain(*moved->terrain);
  EXPECT_EQ(frame_spec_problem(f), "");
}

}  // namespace
}  // namespace shafts
