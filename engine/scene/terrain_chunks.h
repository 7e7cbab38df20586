// The terrain's triangles grouped by the cell of a grid over its x-z bounds,
// so that the camera's terrain pass draws only the chunks in its frustum
// (passes/terrain.h, terrain_chunks_to_draw). Made once per scene, with the
// mesh: a chunk's box is the scene's, not the frame's.
#pragma once
#include <cstdint>
#include <vector>

#include "engine/scene/heightmap.h"

namespace shafts {

// A run of the terrain's index buffer whose triangles lie in one cell, and
// the box of their vertices.
struct TerrainChunk {
  uint32_t first_index = 0, index_count = 0;
  Box3 bounds;
  bool operator==(const TerrainChunk& o) const {
    return first_index == o.first_index && index_count == o.index_count &&
           bounds.lo == o.bounds.lo && bounds.hi == o.bounds.hi;
  }
};

// Chunks of a triangle list: each triangle goes to the cell of a
// `cells` x `cells` grid over the mesh's x-z bounds that holds its
// centroid, keeping its order within the cell; `indices` is reordered to
// match.
std::vector<TerrainChunk> terrain_chunks(const TriangleMesh& mesh, std::vector<uint32_t>& indices,
                                         uint32_t cells);
// 16 x 16 cells: at most 256 draws, while the sample scenes' cameras leave
// out about half of the valley's triangles.
inline constexpr uint32_t kTerrainChunkCells = 16;

}  // namespace shafts
