// Paper §4.1, eq. 1-6 (Fig. 1 step 1): the sky.
//
// Two passes. `sky_integrate` integrates eq. 1 (with g_view, eq. 3, and g_sun
// from the table, eq. 2) per texel of a direction-indexed dome table; as §3
// says, the dome's colour changes only with the sun altitude and the viewpoint
// height, so the renderer keeps the table across frames and runs this pass only
// when those change. `sky` draws the dome per pixel, applying the phase
// functions (eq. 5 corrected, eq. 6) and the sun's intensity. Table layout and
// why the phase factors out exactly: glsl/sky_dome.glsl.
//
// The sun's disc is drawn by `sky` too, per pixel, not in the dome: the
// dome's 128 x 256 texels are ~1.4 x 0.7 degrees, and the disc's radius is
// 0.27 degrees, so the table cannot hold it; per pixel it costs nothing
// outside the few pixels around the sun, follows the disc at any output size,
// and is drawn only where the terrain left the sky uncovered (the depth test)
// and under the clouds' composite (which dims it by their transmittance).
#pragma once
#include <glm/glm.hpp>
#include <optional>

#include "engine/core/atmosphere.h"
#include "engine/graph/graph.h"
#include "engine/scene/frame_spec.h"

namespace shafts {

struct SkyDome {
  ImageHandle rayleigh, mie;  // RGBA16F, SHAFTS_DOME_WIDTH x SHAFTS_DOME_HEIGHT
};

ImageDesc sky_dome_desc(const char* name);
SkyDome sky_integrate_pass(Graph& g, ImageHandle gsun_table, SkyDome dome);
// Draws the sky into `hdr` (cleared first). With `depth`, only the pixels that
// no geometry covered are shaded (depth test EQUAL against the cleared far
// plane), so the sky costs only what is visible.
// The sun's disc is drawn too (see above); `gsun_table` gives its
// transmittance along each of its pixels' rays. `perspective`: the frame's
// projection is a perspective one (a pipeline of its own, glsl/sky.frag).
ImageHandle sky_pass(Graph& g, SkyDome dome, ImageHandle gsun_table, ImageHandle hdr,
                     std::optional<ImageHandle> depth = std::nullopt, bool perspective = false);

// The sun's disc: a uniform disc (no limb darkening) of the atmosphere's
// sun_angular_radius r, whose radiance integrated over its solid angle
// Omega = 2 pi (1 - cos r) is the solar irradiance I_s outside the medium.
// In the image it is attenuated by the transmittance along the ray (g_sun
// without the disk's visible fraction, since each pixel is cut at the
// horizon itself) and box-filtered over each pixel (glsl/sky.frag), so its
// flux in the image is I_s g_sun at any resolution.
double sun_disc_solid_angle(double angular_radius);
// I_s / Omega; zero when the radius is zero (no disc).
glm::dvec3 sun_disc_radiance(const AtmosphereParams& atmosphere);
// The brightest value a pixel of `spec`'s frame can get from the disc (max
// channel, before the pre-exposure): I_s / max(Omega, the smallest pixel's
// solid angle), as a pixel larger than the disc averages it; 0 when the disc
// cannot be in view (a perspective view facing away from it), has no size, or
// is off (FrameSpec::sun_disc).
// The pre-exposure stores it as it is where the exposure can show it
// (engine/frame/frame.cpp, pre_exposure).
double sun_disc_pixel_peak(const FrameSpec& spec);

}  // namespace shafts
