#include "engine/scene/scene_limits.h"

namespace shafts {

namespace {
std::string dims_text(glm::u64vec3 d) {
  return "[" + std::to_string(d.x) + ", " + std::to_string(d.y) + ", " + std::to_string(d.z) + "]";
}
}  // namespace

std::optional<std::string> volume_dims_problem(glm::u64vec3 dims) {
  for (int a = 0; a < 3; ++a) {
    if (dims[a] == 0) return "dims " + dims_text(dims) + " has a zero axis";
    if (dims[a] > kMaxVolumeVoxelsPerAxis)
      return "dims " + dims_text(dims) + " exceeds the limit of " +
             std::to_string(kMaxVolumeVoxelsPerAxis) + " voxels per axis";
  }
  // Each axis is at most 512 here, so the product cannot overflow.
  uint64_t total = dims.x * dims.y * dims.z;
  if (total > kMaxVolumeVoxels)
    return "dims " + dims_text(dims) + " is " + std::to_string(total) +
           " voxels, over the limit of " + std::to_string(kMaxVolumeVoxels);
  return std::nullopt;
}

std::optional<std::string> terrain_size_problem(uint64_t vertices, uint64_t indices) {
  if (vertices > kMaxTerrainVertices)
    return std::to_string(vertices) + " vertices, over the limit of " +
           std::to_string(kMaxTerrainVertices);
  if (indices > kMaxTerrainIndices)
    return std::to_string(indices) + " indices, over the limit of " +
           std::to_string(kMaxTerrainIndices);
  return std::nullopt;
}

}  // namespace shafts
