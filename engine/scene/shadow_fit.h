// The sun's view of the terrain for the shadow map (paper §4.1): an
// orthographic light view-projection fitted to the casters.
#pragma once
#include <glm/glm.hpp>

#include "engine/scene/frame_spec.h"

namespace shafts {

// The sun's orthographic view-projection (camera-relative world -> clip,
// depth 0 nearest the sun) fitted to the terrain in view: the terrain's box in
// light space, its x/y clipped to the light-space box of the view frustum (up
// to the farthest terrain corner), its depth range all of the terrain (every
// caster). Identity without terrain.
glm::dmat4 shadow_fit(const FrameSpec& spec);

}  // namespace shafts
