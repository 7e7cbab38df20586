// The complete example scene of scenes/README.md ("A complete example"), with
// the data files it names, written into a folder: shared by the loader's test
// (engine/scene/scene_test.cpp, SceneFormat.ReadmeExampleLoads) and the frame's
// (tests/frame_graph_test.cpp), so the example stays a scene that loads and
// renders.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/scene/heightmap.h"

namespace shafts::test {

struct ReadmeExample {
  std::filesystem::path gltf;  // <dir>/example.gltf
  std::vector<float> heights;  // the terrain.bin grid's heights, as the loader must recover them
};

// SHAFTS_SOURCE_DIR/scenes/README.md's example into `dir`, with terrain.bin
// (a 6 x 6 grid, 2 km apart, heights 0..1500 m as the accessor's min/max say)
// and cloud.raw (32 x 16 x 32 uint8 voxels of 128).
inline ReadmeExample write_readme_example(const std::filesystem::path& dir,
                                          const std::filesystem::path& readme_md) {
  std::ifstream in(readme_md);
  std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t heading = readme.find("### A complete example");
  if (heading == std::string::npos) throw std::runtime_error("no '### A complete example'");
  size_t open = readme.find("```json\n", heading);
  size_t close = open == std::string::npos ? open : readme.find("```\n", open + 8);
  if (close == std::string::npos) throw std::runtime_error("no ```json block after the heading");
  ReadmeExample ex;
  ex.gltf = dir / "example.gltf";
  std::ofstream(ex.gltf, std::ios::binary) << readme.substr(open + 8, close - open - 8);

  Heightmap m;
  m.nx = m.nz = 6;
  m.origin = {-5000.0, -5000.0};
  m.spacing = {2000.0, 2000.0};
  for (uint32_t i = 0; i < 36; ++i) m.heights.push_back(float(i % 7) * 250.0f);
  ex.heights = m.heights;
  TriangleMesh mesh = grid_mesh(m);
  std::vector<uint16_t> indices(mesh.indices.begin(), mesh.indices.end());
  std::ofstream bin(dir / "terrain.bin", std::ios::binary);
  bin.write(reinterpret_cast<const char*>(mesh.positions.data()),
            std::streamsize(mesh.positions.size() * sizeof(mesh.positions[0])));
  bin.write(reinterpret_cast<const char*>(mesh.normals.data()),
            std::streamsize(mesh.normals.size() * sizeof(mesh.normals[0])));
  bin.write(reinterpret_cast<const char*>(indices.data()),
            std::streamsize(indices.size() * sizeof(uint16_t)));
  std::vector<char> cloud(32 * 16 * 32, char(128));
  std::ofstream(dir / "cloud.raw", std::ios::binary)
      .write(cloud.data(), std::streamsize(cloud.size()));
  return ex;
}

}  // namespace shafts::test
