// libFuzzer target for the scene loader (engine/scene/scene.h): glTF and .glb
// parsing, the shafts extras, buffers, accessors and the raw-volume size
// logic. Built only with clang (-DSHAFTS_FUZZ=ON, see the end of
// CMakeLists.txt); .ci/run runs it for a minute from the seed corpus.
//
// One input is up to four files, separated by kSeparator (a NUL can never
// occur in valid JSON, so the separator never splits a real .gltf):
//
//   <scene> [SEP <a.bin> [SEP <v.raw> [SEP <i.png>]]]
//
// The scene (JSON or .glb, the loader tells them apart by the magic) is
// written as scene.gltf into a private temporary directory, the other parts
// as the files of those fixed names beside it (a missing part is a missing
// file), and load_scene reads them. The seeds refer to a.bin and v.raw, so
// mutations explore the buffers' and the volume's sizes against what the
// JSON declares.
//
// Every SceneError is a correct answer. A finding is anything else: a
// crash, a sanitizer report, another exception escaping, an allocation over
// libFuzzer's -malloc_limit_mb, a slow input (-timeout), a SceneError whose
// message is not the promised one line, or a loaded Scene that breaks the
// loader's promises (indices in range, one normal per position, a density per
// voxel, ...).
//
// The seed corpus is made from the sample scenes at build time:
//   shafts_fuzz_scene_loader --make-seeds SCENES_DIR OUT_DIR
// writes each sample with its terrain subsampled to a small grid and its
// cloud volume to 8 x 4 x 8 voxels (the fuzzer wants inputs of kilobytes),
// as .gltf + .bin, as .glb, with an embedded data: buffer, with float16
// and float32 volumes, and with volumes at the edges of the dims limits.
//
// tinygltf is compiled into this binary from its header (the same 2.7.0
// source as Debian's libtinygltf.so, which this binary's own definitions
// take the place of) so that its parser is instrumented too: coverage guides
// the fuzzer through it, and ASan/UBSan see inside it.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "engine/core/image_io.h"
#include "engine/scene/scene.h"
#include "engine/scene/scene_limits.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr std::string_view kSeparator{"\0shafts-fuzz-file\0", 18};
constexpr const char* kSceneName = "scene.gltf";
constexpr const char* kPartNames[] = {"a.bin", "v.raw", "i.png"};

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "\nfuzz_scene_loader: FINDING: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

void write_file(const fs::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) finding("cannot write " + path.string());
}

// The private directory the inputs are written into; removed at exit.
struct FuzzDir {
  fs::path path;
  FuzzDir() {
    std::string pattern = (fs::temp_directory_path() / "shafts_fuzz_XXXXXX").string();
    if (!mkdtemp(pattern.data())) finding("mkdtemp failed");
    path = pattern;
  }
  ~FuzzDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

// ---- the oracle -------------------------------------------------------------

void check_error(const shafts::SceneError& e, const fs::path& file) {
  const std::string what = e.what();
  if (what.find_first_of("\n\r") != std::string::npos)
    finding("SceneError message spans lines: " + what);
  if (what != e.file + ": " + e.field + ": " + e.problem)
    finding("SceneError what() is not '<file>: <field>: <problem>': " + what);
  if (e.file != file.string()) finding("SceneError names another file: " + what);
  if (e.field.empty() || e.problem.empty()) finding("SceneError without field or problem: " + what);
}

bool finite3(glm::dvec3 v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

void check_scene(const shafts::Scene& s) {
  if (!s.camera) finding("a scene loaded without a camera");
  if (!finite3(s.camera->position) || !finite3(s.camera->forward) || !finite3(s.camera->up))
    finding("a camera that is not finite");
  if (!finite3(s.sun.direction)) finding("a sun direction that is not finite");
  if (s.terrain) {
    const shafts::TriangleMesh& m = s.terrain->mesh;
    if (m.positions.empty() || m.indices.empty() || m.indices.size() % 3 != 0)
      finding("a terrain without whole triangles");
    if (m.normals.size() != m.positions.size()) finding("a terrain without one normal per vertex");
    for (uint32_t i : m.indices)
      if (i >= m.positions.size()) finding("a terrain index out of range");
    if (m.positions.size() > shafts::kMaxTerrainVertices ||
        m.indices.size() > shafts::kMaxTerrainIndices)
      finding("a terrain over the limits");
    if (const auto& h = s.terrain->heightmap)
      if (h->nx < 2 || h->nz < 2 || h->heights.size() != size_t(h->nx) * h->nz)
        finding("a heightmap whose heights do not fill its grid");
  }
  if (s.clouds) {
    const shafts::CloudVolume& c = *s.clouds;
    if (shafts::volume_dims_problem(glm::u64vec3(c.dims))) finding("a volume over the limits");
    if (c.density.size() != c.voxel_count()) finding("a volume without one density per voxel");
    for (float d : c.density)
      if (!(std::isfinite(d) && d >= 0.0f)) finding("a density that is negative or not finite");
  }
}

// ---- the seed corpus --------------------------------------------------------

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void append(std::string& out, const void* data, size_t size) {
  out.append(static_cast<const char*>(data), size);
  while (out.size() % 4) out.push_back('\0');
}

std::string base64(std::string_view in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t n = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) n |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) n |= uint32_t(uint8_t(in[i + 2]));
    out += k[(n >> 18) & 63];
    out += k[(n >> 12) & 63];
    out += i + 1 < in.size() ? k[(n >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[n & 63] : '=';
  }
  return out;
}

// The sample's terrain as a grid of at most 6 x 6 of its vertices, packed as
// scenegen packs it: positions, normals, uint16 indices.
std::string small_terrain(const shafts::Terrain& t, Json& doc) {
  if (!t.heightmap) throw std::runtime_error("a sample terrain without a heightmap");
  const shafts::Heightmap& big = *t.heightmap;
  shafts::Heightmap h = big;
  const uint32_t n = 6, sx = (big.nx - 1) / (n - 1), sz = (big.nz - 1) / (n - 1);
  h.nx = std::min(n, big.nx);
  h.nz = std::min(n, big.nz);
  h.spacing = big.spacing * glm::dvec2(sx, sz);
  h.heights.clear();
  for (uint32_t iz = 0; iz < h.nz; ++iz)
    for (uint32_t ix = 0; ix < h.nx; ++ix) h.heights.push_back(big.height(ix * sx, iz * sz));
  shafts::TriangleMesh mesh = shafts::grid_mesh(h);

  std::string bin;
  const size_t count = mesh.positions.size();
  append(bin, mesh.positions.data(), count * 12);
  append(bin, mesh.normals.data(), count * 12);
  std::vector<uint16_t> idx(mesh.indices.begin(), mesh.indices.end());
  const size_t idx_offset = bin.size();
  append(bin, idx.data(), idx.size() * 2);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);

  doc["accessors"] = Json::array({
      {{"bufferView", 0},
       {"componentType", 5126},
       {"count", count},
       {"type", "VEC3"},
       {"min", {lo.x, lo.y, lo.z}},
       {"max", {hi.x, hi.y, hi.z}}},
      {{"bufferView", 1}, {"componentType", 5126}, {"count", count}, {"type", "VEC3"}},
      {{"bufferView", 2}, {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}},
  });
  doc["bufferViews"] = Json::array({
      {{"buffer", 0}, {"byteOffset", 0}, {"byteLength", count * 12}, {"target", 34962}},
      {{"buffer", 0}, {"byteOffset", count * 12}, {"byteLength", count * 12}, {"target", 34962}},
      {{"buffer", 0},
       {"byteOffset", idx_offset},
       {"byteLength", idx.size() * 2},
       {"target", 34963}},
  });
  doc["buffers"] = Json::array({{{"uri", "a.bin"}, {"byteLength", bin.size()}}});
  return bin;
}

// The sample's volume at `dims` of its voxels, in `type`.
std::string small_volume(const shafts::CloudVolume& c, Json& spec, shafts::VoxelType type,
                         glm::uvec3 dims = {8, 4, 8}) {
  const glm::uvec3 step = glm::max(c.dims / dims, glm::uvec3(1));
  std::string raw;
  for (uint32_t z = 0; z < dims.z; ++z)
    for (uint32_t y = 0; y < dims.y; ++y)
      for (uint32_t x = 0; x < dims.x; ++x) {
        const glm::uvec3 v = glm::min(glm::uvec3(x, y, z) * step, c.dims - 1u);
        const float unit = float(c.voxel(v.x, v.y, v.z) / c.density_scale);  // raw units
        if (type == shafts::VoxelType::kUint8) {
          raw.push_back(char(uint8_t(std::clamp(unit, 0.0f, 1.0f) * 255.0f + 0.5f)));
        } else if (type == shafts::VoxelType::kFloat16) {
          uint16_t h = shafts::float_to_half(unit);
          raw.append(reinterpret_cast<const char*>(&h), 2);
        } else {
          raw.append(reinterpret_cast<const char*>(&unit), 4);
        }
      }
  spec["uri"] = "v.raw";
  spec["dims"] = {dims.x, dims.y, dims.z};
  spec["type"] = shafts::voxel_type_name(type);
  return raw;
}

std::string glb(const Json& doc, const std::string& bin) {
  std::string text = doc.dump();
  while (text.size() % 4) text += ' ';
  std::string out = "glTF";
  auto u32 = [&](uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(uint32_t(12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size())));
  u32(uint32_t(text.size()));
  out += "JSON";
  out += text;
  if (!bin.empty()) {
    u32(uint32_t(bin.size()));
    out.append("BIN\0", 4);
    out += bin;
  }
  return out;
}

std::string input(const std::string& scene, const std::string& bin, const std::string& raw) {
  std::string in = scene;
  if (!bin.empty() || !raw.empty()) in.append(kSeparator).append(bin);
  if (!raw.empty()) in.append(kSeparator).append(raw);
  return in;
}

// The sample's cloud volume spec (nodes[i].extras.shafts.volume), if any.
Json* volume_spec(Json& doc) {
  for (Json& node : doc["nodes"]) {
    auto extras = node.find("extras");
    if (extras == node.end()) continue;
    auto shafts = extras->find("shafts");
    if (shafts == extras->end()) continue;
    auto volume = shafts->find("volume");
    if (volume != shafts->end()) return &*volume;
  }
  return nullptr;
}

int make_seeds(const fs::path& scenes, const fs::path& out) {
  fs::create_directories(out);
  std::vector<fs::path> samples;
  for (const auto& e : fs::directory_iterator(scenes))
    if (e.path().extension() == ".gltf") samples.push_back(e.path());
  std::sort(samples.begin(), samples.end());
  int written = 0;
  auto seed = [&](const std::string& name, const std::string& bytes) {
    write_file(out / name, bytes);
    ++written;
  };
  for (const fs::path& sample : samples) {
    const shafts::Scene s = shafts::load_scene(sample);
    Json doc = Json::parse(read_text(sample));
    const std::string stem = sample.stem().string();
    std::string bin;
    if (s.terrain) bin = small_terrain(*s.terrain, doc);
    Json* volume = volume_spec(doc);
    if (s.clouds && !volume) throw std::runtime_error(stem + ": no volume node in the JSON");
    std::string raw;
    if (s.clouds) raw = small_volume(*s.clouds, *volume, shafts::VoxelType::kUint8);

    seed(stem + ".gltf", input(doc.dump(2), bin, raw));
    Json in_glb = doc;
    if (!bin.empty()) in_glb["buffers"][0].erase("uri");
    seed(stem + ".glb", input(glb(in_glb, bin), "", raw));
    if (!bin.empty()) {
      Json embedded = doc;
      embedded["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
      seed(stem + "-embedded.gltf", input(embedded.dump(), "", raw));
    }
    if (s.clouds) {
      for (shafts::VoxelType t : {shafts::VoxelType::kFloat16, shafts::VoxelType::kFloat32}) {
        Json other = doc;
        std::string other_raw = small_volume(*s.clouds, *volume_spec(other), t);
        seed(stem + "-" + shafts::voxel_type_name(t) + ".gltf",
             input(other.dump(), bin, other_raw));
      }
      // At the edges of the dims limits, one mutation (x + 1, x - 1, x * 2)
      // from a refusal: coverage alone does not lead from 8 to 0 or 513.
      for (glm::uvec3 dims : {glm::uvec3(512, 1, 1), glm::uvec3(1, 1, 1)}) {
        Json other = doc;
        std::string other_raw =
            small_volume(*s.clouds, *volume_spec(other), shafts::VoxelType::kUint8, dims);
        seed(stem + "-" + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" +
                 std::to_string(dims.z) + ".gltf",
             input(other.dump(), bin, other_raw));
      }
    }
  }
  // Every seed must load: a seed that is refused explores only refusals.
  FuzzDir dir;
  for (const auto& e : fs::directory_iterator(out)) {
    std::string bytes = read_text(e.path());
    std::vector<std::string> parts;
    size_t at = 0;
    for (size_t next; parts.size() < 3 && (next = bytes.find(kSeparator, at)) != std::string::npos;
         at = next + kSeparator.size())
      parts.push_back(bytes.substr(at, next - at));
    parts.push_back(bytes.substr(at));
    write_file(dir.path / kSceneName, parts[0]);
    for (size_t i = 1; i < parts.size(); ++i) write_file(dir.path / kPartNames[i - 1], parts[i]);
    check_scene(shafts::load_scene(dir.path / kSceneName));
    for (const char* name : kPartNames) fs::remove(dir.path / name);
  }
  std::printf("fuzz_scene_loader: %d seeds from %zu sample scenes in %s\n", written, samples.size(),
              out.string().c_str());
  return 0;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  if (*argc >= 2 && std::string_view((*argv)[1]) == "--make-seeds") {
    if (*argc != 4) {
      std::fprintf(stderr, "usage: %s --make-seeds SCENES_DIR OUT_DIR\n", (*argv)[0]);
      std::exit(2);
    }
    try {
      std::exit(make_seeds((*argv)[2], (*argv)[3]));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fuzz_scene_loader --make-seeds: %s\n", e.what());
      std::exit(1);
    }
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const FuzzDir dir;
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  std::string_view parts[4];
  size_t n = 0, at = 0;
  for (size_t next; n < 3 && (next = in.find(kSeparator, at)) != std::string_view::npos;
       at = next + kSeparator.size())
    parts[n++] = in.substr(at, next - at);
  parts[n++] = in.substr(at);

  const fs::path scene = dir.path / kSceneName;
  write_file(scene, parts[0]);
  for (size_t i = 0; i < 3; ++i) {
    const fs::path p = dir.path / kPartNames[i];
    std::error_code ec;
    fs::remove(p, ec);
    if (i + 1 < n) write_file(p, parts[i + 1]);
  }

  try {
    check_scene(shafts::load_scene(scene));
  } catch (const shafts::SceneError& e) {
    check_error(e, scene);
  } catch (const std::exception& e) {
    finding(std::string("an exception that is not a SceneError escaped load_scene: ") + e.what());
  } catch (...) {
    finding("a non-std exception escaped load_scene");
  }
  return 0;
}
