// Paper §4.2 (Fig. 1 steps 4a/4b, Fig. 2(b)): clouds by slice-based volume
// rendering with an attenuation buffer, using the shadow-view slices of
// Miyazaki, Dobashi and Nishita (CGIM 2004, the paper's [17]), the same idea
// as Kniss's half-angle slicing: the slices face mid-way between the sun and
// the view directions, so one set of slices serves both the light's
// propagation (sun-side slices first) and the eye's compositing.
//
// Slicing: passes/cloud_slicing.h (CPU geometry, no device).
//
// Passes (a frame with clouds; a frame without has none of them):
//   cloud_attenuation (compute)  density -> attenuation: every layer, one
//       dispatch. The paper updates the buffer slice by slice between eye
//       slices because its attenuation lived in a framebuffer; the update of
//       slab k depends only on the density, so here one pass marches each sun
//       ray through all N planes (glsl/clouds_attenuation.comp).
//   cloud_slices (graphics)  all N eye-view slices, one instanced draw
//       (12 vertices x N instances, in order: primitive order makes the
//       blending sequential), into cloud_accum (RGBA32F: fp16's 11-bit
//       mantissa drops the small increments of many thin slices), depth-tested
//       against the terrain (not written). Reads the attenuation layer of each
//       slice's sun-side boundary (glsl/clouds_slice.{vert,frag}).
//       With slice-based shafts (subtract, subtract32, fullvolume) it also
//       sums the clouds' view optical-depth moments into cloud_view_moments
//       (second attachment, glsl/cloud_view_moments.glsl), from which the
//       shafts rebuild the clouds' transmittance along each view ray.
//   cloud_composite (graphics)  hdr = accum.rgb + (1 - accum.a) hdr, scissored
//       to the box's screen rectangle.
// Graph barriers: attenuation GENERAL -> SHADER_READ_ONLY (compute write ->
// fragment read) and cloud_accum COLOR_ATTACHMENT -> SHADER_READ_ONLY, plus
// the usual transitions of hdr; nothing per slice. 3 passes, 1 draw of N
// slices, whatever N.
//
// Images:
//   cloud_density  R32_SFLOAT 3D, (dims + 2)^3 with a border of zero voxels,
//       the extinction in 1/m (CloudVolume::density, already scaled). R32F for
//       every voxel type: the fastest of R8/R16F/R32F on lavapipe (measured),
//       no second decode, and bit-identical to what the CPU reference reads.
//       Uploaded once per scene by the renderer (upload_cloud_density).
//   cloud_attenuation  R16G16B16A16_SFLOAT 2D array, A x A texels (the sun's
//       orthographic view fitted to the box), N layers: layer j - 1 = G after
//       slabs 0..j-1 (glsl/cloud_attenuation.glsl has the indexing).
//       Memory: A^2 N 8 bytes; A = 128: 128 KiB per slice, 10.4 MiB at 83
//       slices, 32 MiB at 256.
//   cloud_accum  R32G32B32A32_SFLOAT, output size (4.7 MiB at 640x480).
//   cloud_view_moments  R32G32B32A32_SFLOAT, output size (4.7 MiB at 640x480,
//       0.9 MiB at 320x180), only in a frame with clouds and slice-based
//       shafts: rgb (sum tau, sum tau x, sum tau x^2), a 0. RGBA32F, not
//       RGBA16F: x is metres from a reference distance and x^2 reaches 1e7,
//       past fp16's 65504. (No 3-channel format is a blendable attachment.)
//
// Cost on lavapipe (2 cores, cumulus at 640x480, 83 slices; the three
// passes, GPU timer): ~100 ms, about 0.55x of 83 full-screen blended quads
// with one 3D fetch each, timed interleaved with it in the same process. Each
// slice covers 14% of the screen (3.7 M fragments a frame, 1.4% of the screen
// per slice holds cloud). Roughly: rasterising and blending 20%, the density
// fetch of every fragment 25%, the attenuation fetch of the cloudy ones 30%,
// the rest of their shading 20%, the attenuation pass 5-10% (lavapipe books
// it in the next graphics pass's interval). Measured and dropped: an
// occupancy grid of 8^3-voxel bricks fetched before the density (its
// texelFetch costs as much as the trilinear fetch it saves); the stable
// 1 - e^{-x} form (a fifth of the pass). Culling slices to occupied bricks
// would save at most ~25% here (the cloudy fragments dominate).
//
// A fisheye view: no single slicing serves a hemisphere of rays (some cross
// the planes in the opposite order, and the projection bends the slice
// polygons), so there cloud_march (graphics, full screen) replaces
// cloud_slices: each pixel marches its ray through the volume with the same
// light (G_p from the same attenuation buffer) into the same cloud_accum
// (glsl/clouds_march.frag), which cloud_composite puts over the sky.
//
// The terrain's surface reads G_p too (passes/terrain.h): build_frame
// declares the attenuation pass before it.
// The clouds' shadows in the air are the shafts' (step 5).
//
// For the shafts (paper §5, eq. 7): CloudOutputs::attenuation holds G_p for
// every point inside the sun's view of the box at any depth along the sun;
// read it with Access::SampledFragment (or Access::SampledCompute) through a
// sampler2DArray with Device::linear_clamp, and call
// cloud_transmittance_to_sun (glsl/cloud_attenuation.glsl) with the frame's
// uniforms. cloud_box_world gives the box to bound the shielded volume.
#pragma once
#include <array>
#include <optional>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/scene/frame_spec.h"
#include "engine/scene/volume.h"
#include "engine/vk/resources.h"
#include "passes/cloud_slicing.h"

namespace shafts {

struct CloudOutputs {
  ImageHandle hdr;          // the offscreen buffer with the clouds composited
  ImageHandle attenuation;  // G_p: see above and glsl/cloud_attenuation.glsl
  // The view optical-depth moments (glsl/cloud_view_moments.glsl), when asked for.
  std::optional<ImageHandle> view_moments;
};

// The cloud members of FrameUniforms (glsl/shared_types.h); zero without clouds.
void set_cloud_uniforms(const FrameSpec& spec, gpu::FrameUniforms& u);

// The density texture: CloudVolume::density with one voxel of zeros on every
// side, x fastest (what upload_cloud_density uploads).
ImageDesc cloud_density_desc(const CloudVolume& volume);
std::vector<float> padded_cloud_density(const CloudVolume& volume);
// Creates and fills it, left SHADER_READ_ONLY_OPTIMAL for fragment and compute
// shaders (the state build_frame imports it in).
Image upload_cloud_density(Device& device, const CloudVolume& volume);

ImageDesc cloud_attenuation_desc(uint32_t slices);
// cloud_view_moments (above).
ImageDesc cloud_view_moments_desc();

// The three passes (see above); `density` is the imported cloud_density.
ImageHandle cloud_attenuation_pass(Graph& g, ImageHandle density, ImageHandle attenuation);
// `view_moments`, when set, is written as the second attachment (cleared to
// 0); the result holds the written versions.
struct CloudSlicesResult {
  ImageHandle accum;
  std::optional<ImageHandle> view_moments;
};
CloudSlicesResult cloud_slices_pass(Graph& g, ImageHandle gsun_table, ImageHandle density,
                                    ImageHandle attenuation, ImageHandle accum,
                                    std::optional<ImageHandle> depth, const CloudSlicing& slicing,
                                    std::optional<ImageHandle> view_moments = std::nullopt);
// The fisheye's per-pixel march (above) into `accum` (every pixel written);
// `depth`, when set, hides the clouds where the terrain covers the pixel.
ImageHandle cloud_march_pass(Graph& g, ImageHandle gsun_table, ImageHandle density,
                             ImageHandle attenuation, ImageHandle accum,
                             std::optional<ImageHandle> depth);
// `scissor`: x, y, width, height in pixels (the box's screen rectangle).
ImageHandle cloud_composite_pass(Graph& g, ImageHandle accum, ImageHandle hdr,
                                 std::array<uint32_t, 4> scissor);

// Steps 4a/4b for `spec` (which must have clouds): after the sky (and the
// terrain, whose depth hides the slices behind it), before the shafts.
// `view_moments`: also make CloudOutputs::view_moments (for the shafts).
// `attenuation`, when set, is the buffer cloud_attenuation made earlier in
// the frame (for the terrain, which reads G_p before the slices are drawn).
CloudOutputs clouds_pass(Graph& g, const FrameSpec& spec, ImageHandle gsun_table,
                         ImageHandle density, ImageHandle hdr, std::optional<ImageHandle> depth,
                         bool view_moments = false,
                         std::optional<ImageHandle> attenuation = std::nullopt);
// The attenuation buffer of `spec`'s slicing, created and written (the
// cloud_attenuation pass) from the imported `density`.
ImageHandle cloud_attenuation(Graph& g, const FrameSpec& spec, ImageHandle density);

}  // namespace shafts
