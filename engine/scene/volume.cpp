#include "engine/scene/volume.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include "engine/core/image_io.h"  // half_to_float
#include "engine/scene/scene_limits.h"

namespace shafts {

static_assert(std::endian::native == std::endian::little,
              "raw volumes are little-endian and read as they lie in memory");

std::optional<VoxelType> parse_voxel_type(std::string_view name) {
  if (name == "uint8") return VoxelType::kUint8;
  if (name == "float16") return VoxelType::kFloat16;
  if (name == "float32") return VoxelType::kFloat32;
  return std::nullopt;
}

const char* voxel_type_name(VoxelType type) {
  switch (type) {
    case VoxelType::kUint8:
      return "uint8";
    case VoxelType::kFloat16:
      return "float16";
    case VoxelType::kFloat32:
      return "float32";
  }
  return "?";
}

uint32_t voxel_bytes(VoxelType type) {
  switch (type) {
    case VoxelType::kUint8:
      return 1;
    case VoxelType::kFloat16:
      return 2;
    case VoxelType::kFloat32:
      return 4;
  }
  return 0;
}

double CloudVolume::density_at_unit(glm::dvec3 unit) const {
  glm::dvec3 c = unit * glm::dvec3(dims) - 0.5;
  glm::dvec3 base = glm::floor(c);
  glm::dvec3 f = c - base;
  // Far outside, every neighbour is beyond the border; also keeps the
  // integer conversion below in range.
  for (int a = 0; a < 3; ++a)
    if (!(base[a] >= -1.0 && base[a] < double(dims[a]))) return 0.0;
  glm::i64vec3 i0(base);
  double sum = 0.0;
  for (int k = 0; k < 8; ++k) {
    glm::i64vec3 i = i0 + glm::i64vec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    if (i.x < 0 || i.y < 0 || i.z < 0 || i.x >= dims.x || i.y >= dims.y || i.z >= dims.z) continue;
    double w = (k & 1 ? f.x : 1.0 - f.x) * (k & 2 ? f.y : 1.0 - f.y) * (k & 4 ? f.z : 1.0 - f.z);
    sum += w * voxel(uint32_t(i.x), uint32_t(i.y), uint32_t(i.z));
  }
  return sum;
}

std::vector<float> decode_voxels(std::span<const uint8_t> raw, VoxelType type,
                                 double density_scale) {
  const size_t size = voxel_bytes(type);
  const size_t count = raw.size() / size;
  std::vector<float> density(count);
  for (size_t i = 0; i < count; ++i) {
    const uint8_t* p = raw.data() + i * size;
    double value;
    if (type == VoxelType::kUint8) {
      value = *p / 255.0;
    } else if (type == VoxelType::kFloat16) {
      uint16_t bits;
      std::memcpy(&bits, p, 2);
      value = half_to_float(bits);
    } else {
      float f;
      std::memcpy(&f, p, 4);
      value = f;
    }
    float d = float(value * density_scale);
    if (!std::isfinite(value) || !std::isfinite(d) || d < 0.0f) {
      const char* what = std::isnan(value) || std::isnan(d)           ? "NaN"
                         : !std::isfinite(value) || !std::isfinite(d) ? "infinite"
                                                                      : "negative";
      throw std::invalid_argument("voxel " + std::to_string(i) + " has a " + what + " density (" +
                                  std::to_string(value) + " x density_scale " +
                                  std::to_string(density_scale) + ")");
    }
    density[i] = d;
  }
  return density;
}

CloudVolume read_raw_volume(const std::filesystem::path& file, glm::u64vec3 dims, VoxelType type,
                            double density_scale) {
  if (auto problem = volume_dims_problem(dims)) throw std::invalid_argument(*problem);
  const uint64_t need = dims.x * dims.y * dims.z * voxel_bytes(type);
  const std::string name = file.filename().string();

  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw std::invalid_argument(name + " does not exist or is not a file");
  const uint64_t have = std::filesystem::file_size(file, ec);
  if (ec) throw std::invalid_argument(name + ": cannot read its size (" + ec.message() + ")");
  if (have != need) {
    throw std::invalid_argument(name + " holds " + std::to_string(have) + " bytes but dims [" +
                                std::to_string(dims.x) + ", " + std::to_string(dims.y) + ", " +
                                std::to_string(dims.z) + "] of " + voxel_type_name(type) +
                                " need " + std::to_string(need) + " (" +
                                (have < need ? "too short" : "too long") + ")");
  }

  std::vector<uint8_t> raw(need);
  std::ifstream in(file, std::ios::binary);
  if (!in || !in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(need)))
    throw std::invalid_argument(name + ": cannot be read");

  CloudVolume v;
  v.dims = glm::uvec3(dims);
  v.voxel_type = type;
  v.density_scale = density_scale;
  v.density = decode_voxels(raw, type, density_scale);
  return v;
}

CloudVolume resample_volume(const CloudVolume& v, glm::uvec3 dims) {
  if (auto problem = volume_dims_problem(glm::u64vec3(dims))) throw std::invalid_argument(*problem);
  CloudVolume out;
  out.dims = dims;
  out.voxel_type = VoxelType::kFloat32;  // resampled densities are floats
  out.density_scale = v.density_scale;   // for the record only: density is already scaled
  out.unit_cube_to_world = v.unit_cube_to_world;
  out.density.resize(out.voxel_count());
  const glm::dvec3 inv = 1.0 / glm::dvec3(dims);
  for (uint32_t z = 0; z < dims.z; ++z)
    for (uint32_t y = 0; y < dims.y; ++y)
      for (uint32_t x = 0; x < dims.x; ++x)
        out.density[(size_t(z) * dims.y + y) * dims.x + x] =
            float(v.density_at_unit((glm::dvec3(x, y, z) + 0.5) * inv));
  return out;
}

}  // namespace shafts
