// Paper Fig. 1 steps 2-3: the heightmap terrain with aerial perspective along
// the view ray (Rayleigh + Mie in-scattering and extinction, no shadows in the
// medium at this step) and a sun-lit surface attenuated by g_sun with surface
// shadows from the shadow map and, with clouds, their attenuation buffer.
// Shaders: glsl/terrain.{vert,frag}, terrain_clouds.frag, terrain_body.glsl.
#pragma once
#include <optional>

#include "engine/graph/graph.h"
#include "engine/vk/pipelines.h"
#include "engine/vk/resources.h"
#include "passes/scatter_volume.h"

namespace shafts {

// The terrain mesh on the device: interleaved position + normal (2 x vec3,
// world metres), 32-bit indices. Uploaded once per scene by the renderer.
struct TerrainBuffers {
  Buffer vertices{};
  Buffer indices{};
  uint32_t index_count = 0;
};

// Vertex input shared by the terrain and shadow-map pipelines.
GraphicsPipelineDesc terrain_pipeline_desc(const char* name);
void draw_terrain(VkCommandBuffer cmd, const TerrainBuffers& t);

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
                            const TerrainBuffers* terrain,
                            std::optional<ImageHandle> cloud_attenuation = std::nullopt);

}  // namespace shafts
