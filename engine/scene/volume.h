// A cloud as a raw density volume: the 3D texture the cloud and shaft
// passes sample (paper §4.2), and the CPU lookups their tests use.
//
// Raw files hold dims.x * dims.y * dims.z voxels, little-endian, x fastest,
// then y, then z; no header. Density = raw value x density_scale, where a
// uint8 raw value is first normalised to [0, 1] (v / 255); the result is an
// extinction coefficient in 1/m.
#pragma once
#include <cstdint>
#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace shafts {

enum class VoxelType : uint8_t { kUint8, kFloat16, kFloat32 };

// "uint8", "float16", "float32"; nothing for any other name.
std::optional<VoxelType> parse_voxel_type(std::string_view name);
const char* voxel_type_name(VoxelType type);
uint32_t voxel_bytes(VoxelType type);

struct CloudVolume {
  glm::uvec3 dims{0};
  VoxelType voxel_type = VoxelType::kUint8;  // as stored in the file
  double density_scale = 1.0;                // 1/m per (normalised) raw unit
  // Extinction in 1/m, already multiplied by density_scale; voxel (x, y, z)
  // at [(z * dims.y + y) * dims.x + x].
  std::vector<float> density;
  // Maps the unit cube [0, 1]^3 onto the world box the volume fills: the
  // glTF node's world transform.
  glm::dmat4 unit_cube_to_world{1.0};

  size_t voxel_count() const { return size_t(dims.x) * dims.y * dims.z; }
  float voxel(uint32_t x, uint32_t y, uint32_t z) const {
    return density[(size_t(z) * dims.y + y) * dims.x + x];
  }
  // Trilinear between voxel centres, which sit at ((i + 0.5) / dims) in the
  // unit cube; voxels beyond the edges count as zero, as a GPU sampler with a
  // transparent-black border does. For world points, transform once with
  // glm::inverse(unit_cube_to_world).
  double density_at_unit(glm::dvec3 unit) const;
};

// Densities from raw voxel bytes (raw.size() must be a whole number of
// voxels). Throws std::invalid_argument naming the first voxel whose density
// is NaN, infinite or negative.
std::vector<float> decode_voxels(std::span<const uint8_t> raw, VoxelType type,
                                 double density_scale);

// Reads and decodes a raw volume file. Refuses dims beyond scene_limits.h and
// a file whose size is not exactly what dims and type need, before it
// allocates anything of that size. Throws std::invalid_argument with the
// problem in words.
CloudVolume read_raw_volume(const std::filesystem::path& file, glm::u64vec3 dims, VoxelType type,
                            double density_scale);

// The same cloud at another resolution: each new voxel centre samples the old
// volume trilinearly (density_at_unit), over the same world box. For
// experiments on how volume size changes cost and memory (`shafts bench
// --volume-dims`), not for quality: upsampling adds no detail. Refuses dims
// beyond scene_limits.h with std::invalid_argument.
CloudVolume resample_volume(const CloudVolume& v, glm::uvec3 dims);

}  // namespace shafts
