// Paper §5, the slices "only in the shielded volume", taken per pixel: the
// cull mask of the subtract methods' slices. The slices are placed only across
// the shielded volume's bound (passes/shaft_slicing.h), but inside it most of
// what they rasterize is lit: at valley, n = 54, 640x480 only 5.5% of the
// slice fragments had a non-zero shield. A lit fragment adds nothing (it
// discards), yet costs as much as a shadowed one. The mask lets the depth and
// stencil tests drop them before they are shaded:
//   shafts_cull_min1/2  two min maps of the shadow map (1 texel per 8^2 and
//                       per 64^2 texels; kept with the shadow map),
//                       glsl/shafts_cull_min.comp;
//   shafts_cull_ranges  per 8 x 8-pixel tile, the first and last slab whose
//                       part in the tile may be shadowed, from the min maps
//                       (conservative: glsl/shafts_cull_ranges.comp says why);
//   shafts_cull_mask    per pixel, depth = the last such slab in front of the
//                       pixel's ray end, stencil = the first
//                       (glsl/shafts_cull_mask.frag).
// The slices then draw at the depth of their slab's index and are tested
// LESS_OR_EQUAL and, by a per-slice stencil reference, GREATER_OR_EQUAL
// (passes/shafts.cpp, slice_pipeline). Every culled fragment would have
// discarded, so the image is the same bytes with and without the mask
// (tests/shafts_test.cpp). Without VK_EXT_shader_stencil_export (NVIDIA's
// drivers lack it) the mask keeps only its depth bound: the same bytes again
// (tests/capabilities_test.cpp; `--device-without shader_stencil_export`
// runs it on any device), more fragments shaded (passes/README.md).
//
// Bound: the terrain's shadow map, and with clouds the attenuation buffer's
// last layer (glsl/shafts_cull_ranges.comp).
#pragma once
#include <optional>

#include "engine/graph/graph.h"
#include "engine/scene/frame_spec.h"
#include "passes/shaft_slicing.h"

namespace shafts {

// The mask's depth-stencil image (D32_SFLOAT_S8_UINT, the output's size).
ImageDesc shafts_cull_mask_desc();

// Whether `spec`'s slices are culled: a subtract method at full scale, with
// FrameSpec::shaft_cull (the mask is declared only if some slice is drawn).
bool shafts_cull_applies(const FrameSpec& spec);

// The shadow map's two min maps (R32F, 1 texel per 8^2 and per 64^2 of its
// texels). They depend on the shadow map alone, so a frame with terrain keeps
// them across frames with it (engine/frame/frame.h, Persistent).
struct ShadowMinMaps {
  ImageHandle min1, min2;
};
ImageDesc shadow_min_map_desc(int level, uint32_t shadow_map_size);  // level 1 or 2
ShadowMinMaps shadow_min_maps_pass(Graph& g, ImageHandle shadow_map, ShadowMinMaps into);

// Declares the ranges and mask passes and returns the mask. `slicing` is the
// frame's (equal slabs: the subtract methods); `ray_end` shafts_ray_end.comp's
// image. With clouds, `cloud_attenuation` (G_p) bounds their shadow too.
// `interleaved`: the slices sample their slabs at interleaved offsets
// (glsl/shafts_interleave.glsl), which the mask's refinement must test.
ImageHandle shafts_cull_pass(Graph& g, const ShaftSlicing& slicing, ImageHandle ray_end,
                             ImageHandle shadow_map, ShadowMinMaps min_maps,
                             std::optional<ImageHandle> cloud_attenuation, uint32_t width,
                             uint32_t height, bool interleaved);

// The stencil reference of slab k, and what the mask stores for its first slab
// (at most 255: q = ceil(n / 256) slabs share a value).
uint32_t shafts_cull_stencil_step(uint32_t slice_count);

}  // namespace shafts
