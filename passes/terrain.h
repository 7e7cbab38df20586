// Paper Fig. 1 steps 2-3: the heightmap terrain with aerial perspective along
// the view ray (Rayleigh + Mie in-scattering and extinction, no shadows in the
// medium at this step) and a sun-lit surface attenuated by g_sun with surface
// shadows from the shadow map and, with clouds, their attenuation buffer.
// Shaders: glsl/terrain.vert, terrain_gbuffer.frag, terrain.frag (also built
// as terrain_clouds.frag, cmake/shader_variants.cmake).
#pragma once
#include <optional>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/scene/frame_spec.h"
#include "engine/scene/heightmap.h"
#include "engine/scene/scene.h"
#include "engine/vk/pipelines.h"
#include "engine/vk/resources.h"
#include "passes/scatter_volume.h"

namespace shafts {

// The terrain mesh as the frame's graph imports it (terrain_import): the
// buffers the renderer uploaded (interleaved position + normal, 2 x vec3
// world metres; 32-bit indices grouped by chunk), and the chunks of the
// scene's terrain (Terrain::chunks; empty: one draw of every index).
struct TerrainMesh {
  BufferHandle vertices, indices;
  uint32_t index_count = 0;
  std::vector<TerrainChunk> chunks;
};
TerrainMesh terrain_import(Graph& g, const Terrain& terrain);
// The vertex buffer's contents for the mesh (what terrain_import declares).
std::vector<float> terrain_vertex_data(const TriangleMesh& mesh);

// The camera the terrain pass culls and orders its chunks for: a perspective
// camera's view-projection of camera-relative positions and its position;
// none for a projection no frustum bounds (the fisheye), which draws them all.
struct TerrainCamera {
  glm::dmat4 view_proj{1.0};
  glm::dvec3 position{0.0};
};
std::optional<TerrainCamera> terrain_camera(const FrameSpec& spec);
// The chunks any part of which may be in the camera's frustum (conservative:
// a box is left out only when all its corners are beyond one side plane, or
// behind the camera), nearest box centre first; every chunk, in order,
// without a camera.
std::vector<uint32_t> terrain_chunks_to_draw(const std::vector<TerrainChunk>& chunks,
                                             const std::optional<TerrainCamera>& camera);

// Vertex input shared by the terrain and shadow-map pipelines.
GraphicsPipelineDesc terrain_pipeline_desc(const char* name);
// Binds the mesh's buffers (declared by the pass, PassBuilder::mesh) and draws every index.
void draw_terrain(PassContext& ctx, const TerrainMesh& t);

struct TerrainOutputs {
  ImageHandle hdr, depth;
};

// Clears `hdr` and `depth` (reverse-Z: 0 is the far plane) and draws the
// terrain; its aerial perspective comes from the camera's scattering volume.
//
// Two passes: "terrain" rasterises the mesh into depth and two fp32 surface
// buffers (glsl/terrain_gbuffer.frag: position, n.l, the receiver plane),
// then "terrain_shade" shades a full-screen triangle where the depth is not
// the far plane (terrain.frag / terrain_clouds.frag). Why: lavapipe runs a
// fragment shader on whole 4 x 4 blocks, once per triangle touching the
// block, and the terrain's triangles cover ~10 pixels on screen, so the
// forward shading ran the full shader (PCF, aerial perspective, g_sun) on
// several times the pixels it kept; the full-screen pass runs it once per
// block of visible terrain. The image is the same bit for bit (every input
// of the shading is stored exactly). Measured at the code (passes/terrain.cpp).
// With clouds, `cloud_attenuation` is their attenuation buffer
// (CloudOutputs::attenuation, passes/clouds.h), already written: the
// surface's sunlight is multiplied by G_p there (glsl/terrain_clouds.frag).
TerrainOutputs terrain_pass(Graph& g, ImageHandle gsun_table, ImageHandle shadow_map,
                            const ScatterVolume& volume, ImageHandle hdr, ImageHandle depth,
                            const TerrainMesh& terrain,
                            std::optional<ImageHandle> cloud_attenuation = std::nullopt,
                            const std::optional<TerrainCamera>& camera = std::nullopt);

}  // namespace shafts
