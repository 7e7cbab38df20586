// Paper Fig. 1 steps 2-3: the shadow map of the terrain, "which stores the
// depth from the light source", D32, orthographic from the sun and fitted to
// the terrain in view (engine/frame/frame.cpp: shadow_fit). The terrain pass uses it
// for surface shadows; the shafts pass (step 5) uses it for V(t_k), eq. 7.
#pragma once
#include "engine/graph/graph.h"

namespace shafts {

struct TerrainBuffers;

ImageDesc shadow_map_desc(uint32_t size);
// Writes the depth of `terrain` seen from the sun into `shadow_map`.
ImageHandle shadow_map_pass(Graph& g, ImageHandle shadow_map, const TerrainBuffers* terrain);

}  // namespace shafts
