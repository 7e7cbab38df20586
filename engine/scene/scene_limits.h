// The sizes a scene file may ask for. The loader checks every stated size
// against these BEFORE it allocates or reads anything of that size, so a
// hostile or corrupt file is refused with a one-line message instead of
// exhausting memory. scenes/README.md lists them for scene authors.
#pragma once
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>

namespace shafts {

// Cloud volumes: 512 voxels per axis is beyond any 3D texture this project
// uploads; 64 Mi voxels is 256 MiB of float densities in memory.
inline constexpr uint32_t kMaxVolumeVoxelsPerAxis = 512;
inline constexpr uint64_t kMaxVolumeVoxels = 64ull * 1024 * 1024;

// Terrain: 4 Mi vertices is a 2048 x 2048 heightmap; a grid has about two
// triangles per vertex, so 8 Mi triangles.
inline constexpr uint64_t kMaxTerrainVertices = 4ull * 1024 * 1024;
inline constexpr uint64_t kMaxTerrainIndices = 3ull * 8 * 1024 * 1024;

// Files: no single file the loader reads (.gltf, .glb, .bin, .raw) may be
// larger than this, and all files of one scene together no larger than the
// total. The largest legal volume (64 Mi float32 voxels) is exactly 256 MiB.
inline constexpr uint64_t kMaxSceneFileBytes = 256ull * 1024 * 1024;
inline constexpr uint64_t kMaxSceneTotalBytes = 768ull * 1024 * 1024;

// JSON: arrays and objects nested at most this deep. glTF itself nests about
// 7 deep; tinygltf converts extras and extensions recursively, so a deeper
// file (100000 brackets is a 200 KB file) would overflow the stack.
inline constexpr uint32_t kMaxJsonDepth = 64;
// JSON: at most this many values. Parsed JSON takes about 200 bytes of memory
// per value (twice parsed: here and in tinygltf), so the file-size limit alone
// would let a 256 MiB file of "0,0,0,..." take 25 GB; the sample scenes have
// about 150 values (their data is in .bin and .raw files).
inline constexpr uint64_t kMaxJsonValues = 256 * 1024;

// Render settings: output extent per axis and slice counts.
inline constexpr uint32_t kMaxRenderExtent = 16384;
inline constexpr uint32_t kMaxSlices = 4096;

// Each returns what is wrong in words ("dims [0, 64, 128] ..."), or nothing
// when the size is within the limits.
std::optional<std::string> volume_dims_problem(glm::u64vec3 dims);
std::optional<std::string> terrain_size_problem(uint64_t vertices, uint64_t indices);

}  // namespace shafts
