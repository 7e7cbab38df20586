// The sun's view of the terrain for the shadow map (paper §4.1): an
// orthographic light view-projection fitted to the casters.
#pragma once
#include <glm/glm.hpp>

#include "engine/scene/frame_spec.h"

namespace shafts {

// The shadow map's fit to the static casters, not to the camera: the light-space
// box (x, y across the sun's view, depth along it) of the terrain's bounding
// box, in a frame anchored to the scene (the box's centre), so that the map's
// contents depend only on the terrain and the sun and the map is kept across
// camera moves (engine/frame/renderer.cpp). The shadow-map pass draws with it.
// Identity without terrain.
struct ShadowFit {
  glm::dvec3 anchor{0.0};             // world (m), exactly a float vec3 (the pass pushes it so)
  glm::dmat4 light_from_anchor{1.0};  // (world - anchor) -> clip, depth 0 nearest the sun
  double texel = 0;                   // one texel's width across the sun's view at `size` (m)
};
ShadowFit shadow_map_fit(const FrameSpec& spec);

// The same fit for camera-relative positions (what the terrain and shafts
// shaders apply to `rel`): light_from_anchor * translate(camera - anchor),
// composed in double, so planet-scale coordinates cancel before anything is
// rounded to float. Identity without terrain.
glm::dmat4 shadow_fit(const FrameSpec& spec);

}  // namespace shafts
