#include "engine/scene/terrain_chunks.h"

#include <algorithm>
#include <cmath>

#include "engine/scene/scene.h"

namespace shafts {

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

void chunk_terrain(Terrain& t) {
  t.chunks = terrain_chunks(t.mesh, t.mesh.indices, kTerrainChunkCells);
}

}  // namespace shafts
