// Scenes: one glTF 2.0 file (.gltf with external or embedded buffers, or
// .glb) holding the camera, the sun, the terrain, the cloud volume and the
// atmosphere. scenes/README.md is the format's specification, with a
// complete example; this loader is its reference.
//
// The loader trusts nothing in the file: every index, accessor range,
// component type, count and number is checked here (not left to tinygltf),
// every size is checked against scene_limits.h before anything of that size
// is allocated, and every problem is a SceneError whose what() is one line:
//   <file>: <field>: <problem>
// e.g. "valley.gltf: accessors[2].count: 40000 indices but ...".
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/atmosphere.h"
#include "engine/scene/camera.h"
#include "engine/scene/heightmap.h"
#include "engine/scene/terrain_chunks.h"
#include "engine/scene/volume.h"

namespace shafts {

struct SceneError : std::runtime_error {
  SceneError(std::string file, std::string field, std::string problem);
  std::string file;     // the scene file as given to load_scene
  std::string field;    // where in it, as a glTF JSON path: "nodes[3].camera", "file", "json"
  std::string problem;  // what is wrong, one line
};

struct Terrain {
  // World-space triangle list (node transforms applied); normals from the
  // file, or computed (area-weighted) when the file has none.
  TriangleMesh mesh;
  // Present when the mesh is a regular axis-aligned grid split along one
  // diagonal (recover_heightmap); the exact CPU queries need it. The sample
  // scenes always have one.
  std::optional<Heightmap> heightmap;
  uint32_t node = 0;  // glTF node index, for messages
  // mesh.indices grouped by chunk (chunk_terrain); empty: not chunked (a
  // terrain made by hand), drawn in one piece.
  std::vector<TerrainChunk> chunks;
};

// Groups t.mesh.indices by chunk and sets t.chunks, from the mesh's positions
// and bounds. The loader calls it; so must code that changes a terrain's mesh.
void chunk_terrain(Terrain& t);

// Every field unset means "the renderer's default".
struct RenderSettings {
  std::optional<uint32_t> width, height;  // output pixels
  std::optional<uint32_t> shaft_slices;   // sampling slices for shafts (paper §5, Fig. 7)
  std::optional<uint32_t> cloud_slices;   // sampling slices for clouds (paper §4.2, 83)
  std::optional<std::string> method;      // shaft method name, as the renderer spells it
  std::optional<double> ambient;          // older name of cloud_ambient (what it sets), >= 0
  std::optional<double> cloud_ambient;    // the clouds' constant ambient term (paper §7), >= 0
  std::optional<double> terrain_ambient;  // the terrain's skylight, a fraction of the sun's, >= 0
};

struct Scene {
  std::string path;  // as given to load_scene
  std::string name;  // the glTF scene's name, else the file's stem
  // Always set by load_scene (a scene without a camera is refused); optional
  // so that programs may build a Scene and place the camera themselves.
  std::optional<Camera> camera;
  Sun sun;
  std::optional<Terrain> terrain;
  std::optional<CloudVolume> clouds;
  // Earth defaults overridden by the scene's extras; sun_irradiance already
  // includes the sun light's color x intensity.
  AtmosphereParams atmosphere;
  RenderSettings settings;
  // Every file load_scene read, the scene file first, each once and with its
  // path as it was opened (its buffers' uris decoded as tinygltf decodes
  // them): the files whose contents the scene is made of.
  std::vector<std::filesystem::path> files;
};

// Throws SceneError on any problem; never crashes on bad input.
Scene load_scene(const std::filesystem::path& path);

// A field the loader accepts under an object's `extras.shafts`: the one list
// its unknown-field check reads, and the one scenes/README.md's table of
// fields is generated from (.ci/doc-tables).
struct SceneField {
  const char* object;   // "scene.extras.shafts.render": where the field sits
  const char* name;     // "width"
  std::string value;    // what it must be: "1..16384"
  std::string meaning;  // what it sets, its unit and default
};
const std::vector<SceneField>& scene_fields();

}  // namespace shafts
