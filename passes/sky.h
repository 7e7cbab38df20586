// Paper §4.1, eq. 1-6 (Fig. 1 step 1): the sky.
//
// Two passes. `sky_integrate` integrates eq. 1 (with g_view, eq. 3, and g_sun
// from the table, eq. 2) per texel of a direction-indexed dome table; as §3
// says, the dome's colour changes only with the sun altitude and the viewpoint
// height, so the renderer keeps the table across frames and runs this pass only
// when those change. `sky` draws the dome per pixel, applying the phase
// functions (eq. 5 corrected, eq. 6) and the sun's intensity. Table layout and
// why the phase factors out exactly: glsl/sky_dome.glsl.
#pragma once
#include <optional>

#include "engine/graph/graph.h"

namespace shafts {

struct SkyDome {
  ImageHandle rayleigh, mie;  // RGBA16F, SHAFTS_DOME_WIDTH x SHAFTS_DOME_HEIGHT
};

ImageDesc sky_dome_desc(const char* name);
SkyDome sky_integrate_pass(Graph& g, ImageHandle gsun_table, SkyDome dome);
// Draws the sky into `hdr` (cleared first). With `depth`, only the pixels that
// no geometry covered are shaded (depth test EQUAL against the cleared far
// plane), so the sky costs only what is visible.
ImageHandle sky_pass(Graph& g, SkyDome dome, ImageHandle hdr,
                     std::optional<ImageHandle> depth = std::nullopt);

}  // namespace shafts
