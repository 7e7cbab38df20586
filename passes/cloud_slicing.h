// Paper §4.2 (Fig. 2(b)): how the clouds are sliced, with the shadow-view
// slices of Miyazaki, Dobashi and Nishita (CGIM 2004, the paper's [17])
// (passes/clouds.h draws them). All on the CPU, no device; tested in
// cloud_slicing_test.cpp.
//
// Slicing (cloud_slicing):
// - v is the camera's forward direction, l the direction to the sun. If
//   dot(l, v) >= 0 (the sun ahead of the viewer) the normal is
//   s = normalize(l + v) and the eye composites back to front ("over");
//   otherwise s = normalize(l - v), front to back ("under"). Either way
//   dot(l, s) >= cos 45 deg and |dot(v, s)| >= cos 45 deg, so s never
//   degenerates: the sun exactly behind the viewer gives s = l = -v, exactly
//   ahead s = l = v. Slices are processed from the sun side (largest
//   dot(rel, s)) in both cases. v is the forward direction rather than the
//   direction to the cloud because every visible ray is then within the
//   frustum's half-diagonal of v, and rays within 45 degrees of v cross the
//   planes in one order.
// - The slices cover only the box (occupied_unit_box: the part of the volume
//   that holds any cloud; its extent along s, cut into N slabs of
//   equal thickness dd, slice plane at each slab's centre: the midpoint rule)
//   and are the box-plane polygons, so they are clipped to the cloud's screen
//   footprint. N is the scene's cloud_slices, default 83 (the paper's).
// - Per slab the optical depth along a view ray is sigma dd / |dot(dir, s)|
//   and along the light sigma dd / dot(l, s), sigma taken at the ray's point
//   on the slice plane.
#pragma once
#include <array>
#include <cstdint>
#include <glm/glm.hpp>

#include "engine/scene/frame_spec.h"
#include "engine/scene/volume.h"

namespace shafts {

// The part of the volume's unit cube where the density can be non-zero: the
// voxels above zero, widened by the one voxel over which trilinear filtering
// spreads each. Slices, the sun's view and the screen rectangle are fitted to
// it (cumulus: 73% of the volume node's box). The whole cube when every voxel
// is zero.
struct CloudBox {
  glm::dvec3 lo{0.0}, hi{1.0};  // unit-cube coordinates
};
CloudBox occupied_unit_box(const CloudVolume& volume);
// That box as a map from the unit cube to world space (a parallelepiped).
glm::dmat4 cloud_box_to_world(const CloudVolume& volume);
// Its eight corners in world space (m), corner i the image of the unit cube's
// (i & 1, (i >> 1) & 1, (i >> 2) & 1): outside it the clouds are empty, so it
// bounds whatever they shield (the shafts' sampling volume).
std::array<glm::dvec3, 8> cloud_box_world(const CloudVolume& volume);

// World -> camera-relative world (a translation by -camera.position).
glm::dmat4 camera_shift(const FrameSpec& spec);
// cloud_box_world relative to the camera (spec must have clouds).
std::array<glm::dvec3, 8> cloud_box_rel(const FrameSpec& spec);

// How a frame slices its clouds (see above). Camera-relative world frame.
struct CloudSlicing {
  glm::dvec3 normal{0, 1, 0};  // s, unit
  bool back_to_front = true;   // dot(sun, forward) >= 0
  double d_max = 0;            // largest dot(rel, s) over the box
  double spacing = 0;          // slab thickness dd along s (m)
  double light_path = 0;       // dd / dot(sun, s): a slab's length along the sun (m)
  uint32_t count = 0;          // N
  glm::dmat4 sun_view{1.0};    // rel -> (u, v, dot(rel, sun), 1), (u, v) in [0,1]^2 over the box
};
CloudSlicing cloud_slicing(const FrameSpec& spec);

// Side of the attenuation buffer in texels (A above).
constexpr uint32_t kCloudAttenuationSize = 128;

// The box's screen rectangle for `spec` (the whole output when a corner is
// behind the near plane).
std::array<uint32_t, 4> cloud_screen_rect(const FrameSpec& spec);

}  // namespace shafts
