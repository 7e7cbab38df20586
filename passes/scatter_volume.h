// The camera's scattering volume (beyond the paper; as Hillaire 2020's
// aerial-perspective volume and Wronski 2014's froxels): a compute pass
// writes frustum-aligned 3D images of the UNSHADOWED single scattering seen
// from the camera (paper §4, eq. 1-3, real altitude-varying densities, g_sun
// from the table of eq. 2), once per frame, so that the passes that need that
// scattering at many points read it with one filtered fetch instead of
// integrating it per pixel:
//   - the terrain's aerial perspective (paper Fig. 1 step 3; terrain.frag),
//     and the full-volume baseline's resolve, which takes out exactly what
//     the terrain put in;
//   - I_v of eq. 7 at the real density with g_view, in the slices of the
//     subtract and full-volume methods (shafts_slice.frag), at the
//     density mode `local`.
// The ray march (passes/raymarch.h) does not read it: it stays an
// independent reference. Layout and contents: glsl/scatter_volume.glsl;
// shader glsl/scatter_volume.comp.
#pragma once
#include "engine/graph/graph.h"
#include "engine/scene/frame_spec.h"
#include "glsl/shared_types.h"
#include "passes/shaft_slicing.h"

namespace shafts {

struct ScatterVolume {
  ImageHandle rayleigh, mie, extinction;
};

// The distance the volume's last depth slice lies at: the farthest point a
// reader can ask for (the terrain's farthest corner; the farthest point of
// the subtract slices' shielded bound inside the view volume, from the
// frame's `slicing` for those methods and from the bound they would have for
// every other, so that the terrain's aerial perspective does not depend on
// the shafts method), for FrameUniforms::scatter_volume_far.
double scatter_volume_far(const FrameSpec& spec, const ShaftSlicing& slicing);

// Declares the pass (it is culled when no pass reads the volume).
ScatterVolume scatter_volume_pass(Graph& g, ImageHandle gsun_table);

}  // namespace shafts
