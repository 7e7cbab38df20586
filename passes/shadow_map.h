// Paper Fig. 1 steps 2-3: the shadow map of the terrain, "which stores the
// depth from the light source", D32, orthographic from the sun and fitted to
// the whole terrain (engine/scene/shadow_fit.h), not to the camera: a
// persistent image (engine/frame/frame.h), drawn only when the terrain, the sun
// or its size change. The terrain pass uses it for surface shadows; the shafts
// pass (step 5) uses it for V(t_k), eq. 7.
#pragma once
#include "engine/graph/graph.h"
#include "engine/scene/shadow_fit.h"

namespace shafts {

struct TerrainMesh;  // passes/terrain.h

ImageDesc shadow_map_desc(uint32_t size);
// Writes the depth of `terrain` seen from the sun, as `fit` places it, into
// `shadow_map`. It reads no per-frame uniform: what it draws depends on the
// terrain and the fit only.
ImageHandle shadow_map_pass(Graph& g, ImageHandle shadow_map, const ShadowFit& fit,
                            const TerrainMesh& terrain);

}  // namespace shafts
