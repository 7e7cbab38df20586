// Paper §5 (Fig. 3, eq. 7): where the shafts' sampling slices go (passes/shafts.h
// draws them). All on the CPU, no device; tested in shaft_slicing_test.cpp.
// - Orientation: the clouds' half-angle rule (passes/clouds.h): the normal is
//   mid-way between the sun and the view direction, normalize(l + v) with the
//   sun ahead, normalize(l - v) behind; here it is flipped, if need be, to
//   point away from the camera (dot(n, forward) > 0: the same planes), so a
//   plane is D = dot(rel, n) > 0 and the ray through a pixel meets it at
//   t = D / dot(n, dir). Sun exactly ahead or behind: n = forward.
// - Placement: n slabs along n over [D_lo, D_hi], the extent of the shielded
//   volume's bound inside the view volume (coverage = that extent over the
//   view volume's), each slice at its slab's centre; Delta t_k =
//   dD_k / dot(n, dir) per pixel (shafts_slice.frag). The subtract
//   methods' slabs are equal (the bound is tens of km deep at most). The
//   full-volume baseline's span the view volume out to the top of the
//   atmosphere, hundreds of km: equal slabs would leave the first tens of km,
//   where nearly all the in-scattering and every shadow is, a handful of
//   slices, so its slab boundaries are D_lo + (D_hi - D_lo) (k / n)^2, the
//   quadratic spacing of the sky and terrain integrators (scattering.glsl).
// - Bound (README: the shielded bound), conservative, as convex polytopes:
//   terrain: the shadow map's own volume (its light-space x/y square, on the
//     far side of its near plane: outside it the sampler reads lit, so V = 1
//     there by construction), under the terrain's highest point (sunlight
//     comes from above: nothing higher is shadowed) and above the lowest
//     point a ray can see (the terrain's lowest point or the ground sphere's,
//     whichever is lower);
//   clouds: the attenuation buffer's volume likewise (the sun's view of the
//     cloud box, beyond its sun-side face, under its top).
//   The view volume is the frustum from the near plane out to where rays
//   leave the atmosphere (or meet the ground sphere). Each slice is drawn as
//   the convex polygon plane ∩ bound ∩ view volume, projected: fragments
//   outside the bound are never shaded. A tighter bound than the true shadow
//   would drop shadow; a looser one only costs slices.
#pragma once
#include <glm/glm.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "engine/scene/frame_spec.h"

namespace shafts {

// A half-space a . x <= w of camera-relative space (a = xyz, unit).
using HalfSpace = glm::dvec4;
using Polytope = std::vector<HalfSpace>;

// The extent [min, max] of dot(x, n) over a bounded convex polytope (its
// vertices, found from every triple of planes); nothing when it is empty.
std::optional<std::pair<double, double>> polytope_extent(const Polytope& p, const glm::dvec3& n);
// The largest distance from the origin (the camera) of a bounded convex
// polytope's points, i.e. of its vertices; 0 when it is empty.
double polytope_farthest(const Polytope& p);

struct ShaftSlicing {
  glm::dvec3 normal{0, 0, -1};          // n, unit, dot(n, forward) > 0
  double view_min = 0, view_max = 0;    // the view volume along n
  double bound_min = 0, bound_max = 0;  // the slices' range along n
  double spacing = 0;                   // mean dD
  bool quadratic = false;               // slab boundaries (k / n)^2 (fullvolume)
  uint32_t count = 0;                   // slices (0: nothing to slice)
  double coverage = 0;                  // (bound range) / (view range)
  double rho_r = 1, rho_m = 1;          // I_v's constant densities (decision 2)
  std::vector<Polytope> bounds;         // the shielded volume's (terrain, clouds)
  Polytope view;                        // the view volume (bounded)
  // The farthest distance from the camera of any point of the shielded
  // bounds inside the view volume (0 without bounds): where shadow can reach.
  double shielded_farthest() const;
  // Slab k's boundaries along n; its slice is at their mean.
  double boundary(uint32_t k) const {
    const double s = double(k) / double(count);
    return bound_min + (bound_max - bound_min) * (quadratic ? s * s : s);
  }
  double plane(uint32_t k) const { return 0.5 * (boundary(k) + boundary(k + 1)); }
  double thickness(uint32_t k) const { return boundary(k + 1) - boundary(k); }
};

// How `spec` slices (for its method: the full view volume for fullvolume).
ShaftSlicing shaft_slicing(const FrameSpec& spec);
// Its first part, which no method changes: the slice normal, the view volume
// and the shielded bounds, for any perspective view with an occluder (method
// none included; empty otherwise). Slabs, count and densities are left unset.
ShaftSlicing shaft_bound(const FrameSpec& spec);

// The constant densities of I_v (README: I_v's density): the real densities
// at spec.shaft_density_altitude if set; else their mean over the part of the
// view rays that lies inside the shielded bound (64 rays over the screen, up
// to where they meet the terrain's heightmap or the ground sphere): the
// constant medium then scatters, over the volume the slices sample, as much
// as the real one does. (Measured alternatives: tests/shafts_test.cpp.)
std::pair<double, double> shaft_constant_density(const FrameSpec& spec, const ShaftSlicing& s);

struct SlicePolygon {
  double d = 0;                 // D_k
  double thickness = 0;         // dD_k
  std::vector<glm::dvec2> ndc;  // convex, 3 to kMaxSliceVertices vertices
  uint32_t index = 0;           // k, the slab's place in ShaftSlicing (0 nearest)
};
constexpr size_t kMaxSliceVertices = 12;  // what the push constants hold

// The slices to draw: plane ∩ bound ∩ view volume in normalised device
// coordinates (the convex hull where two bounds overlap one plane); slices
// that miss every bound are left out.
std::vector<SlicePolygon> shaft_slice_polygons(const FrameSpec& spec, const ShaftSlicing& s);
// The mean fraction of the screen the slices cover (the fill relative to
// full-screen slices).
double shaft_fill(const std::vector<SlicePolygon>& polygons, uint32_t count);

}  // namespace shafts
