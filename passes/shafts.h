// Paper §5 (Fig. 1 step 5, Fig. 3, eq. 7): shafts of light. The sky,
// terrain and cloud passes hold the scattering WITHOUT shadows; this step
// takes out what the terrain and the clouds shield:
//   I_sh(t_k) = (1 - G_p(t_k) V(t_k)) I_v(t_k) Delta t_k      (eq. 7)
// summed over sampling slices placed only across the shielded volume.
// Methods (FrameSpec::shaft_method; one file each):
//   subtract    the paper's: the slices' shielded sum blended (ADD) into its
//               own RGBA16F image, then subtracted from the buffer once
//               (passes/shafts_subtract.h, which says why not in place)
//   subtract32  the same slices summed in an RGBA32F accumulator
//   subtract_inplace  the paper's blending taken literally: every slice
//               REVERSE_SUBTRACTed straight into the RGBA16F buffer
//   fullvolume  the Dobashi et al. 2002 baseline: slices through the whole
//               view volume accumulating the lit in-scattering directly, in
//               fp32 (passes/shafts_fullvolume.h)
//   raymarch    the fp32 per-pixel reference (passes/raymarch.h)
// Every method ends by clamping negative results to zero and counting the
// clamped pixels (glsl/shafts_stats.glsl).
//
// Slices: passes/shaft_slicing.h (CPU geometry, no device).
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "engine/graph/graph.h"
#include "engine/scene/frame_spec.h"
#include "engine/vk/pass_builder.h"
#include "engine/vk/pipelines.h"
#include "passes/scatter_volume.h"
#include "passes/shaft_slicing.h"
#include "passes/sky.h"

namespace shafts {

// The shafts members of FrameUniforms (glsl/shared_types.h); zero without
// shafts. `slicing` is shaft_slicing(spec), computed once per frame.
void set_shaft_uniforms(const FrameSpec& spec, const ShaftSlicing& slicing, gpu::FrameUniforms& u);

struct ShaftInputs {
  ImageHandle hdr;               // the unshadowed offscreen buffer (pre-exposed RGBA16F)
  ImageHandle gsun_table;        // g_sun (eq. 2)
  SkyDome dome;                  // fullvolume takes the sky's in-scattering out with it
  ScatterVolume scatter_volume;  // I_v at the real density (passes/scatter_volume.h)
  std::optional<ImageHandle> ray_end, shadow_map;  // with terrain
  // With terrain and culled slices (passes/shafts_cull.h): the shadow map's
  // min maps, kept with it; without terrain they are made from a lit 1x1 map.
  std::optional<ImageHandle> shadow_min1, shadow_min2;
  // With terrain and the epipolar method's min/max trees: the shadow map's
  // block min/max map, kept with it (passes/epipolar.h).
  std::optional<ImageHandle> shadow_minmax;
  // With terrain: its reverse-Z depth, which the slices are depth-tested
  // against (read-only; the version the sky and clouds passes tested against).
  std::optional<ImageHandle> depth;
  std::optional<ImageHandle> cloud_attenuation, cloud_density;  // with clouds
  // With clouds, for the slice methods: CloudOutputs::view_moments (the
  // clouds' view transmittance, glsl/cloud_view_moments.glsl).
  std::optional<ImageHandle> cloud_view_moments;
};

// What each method's last pass returns: the buffer with the shafts, and the
// statistics image it counted the clamped pixels into (both new versions).
struct ShaftResult {
  ImageHandle hdr, stats;
};

struct ShaftOutputs {
  ImageHandle hdr;    // with the shafts
  ImageHandle stats;  // R32F, one texel per workgroup (kLocalSize^2 pixels): pixels clamped at zero
  double coverage = 0, fill = 0;
  uint32_t slices = 0;
};

// Where each pixel's view ray ends (RG32F: r the distance to the terrain, or
// on the sky to the ground sphere or the top of the atmosphere; g 1 on
// terrain) from the terrain pass's reverse-Z depth (glsl/shafts_ray_end.comp).
// Declared right after the terrain pass: the shafts read it instead of the
// depth image, which the sky and cloud passes then use as a read-only depth
// attachment.
ImageDesc shaft_ray_end_desc();
ImageHandle shafts_ray_end_pass(Graph& g, ImageHandle depth);

// Step 5 for `spec` (spec.has_shafts()): after the sky, terrain and clouds,
// before the output pass. `slicing` is shaft_slicing(spec), the frame's.
ShaftOutputs shafts_pass(Graph& g, const FrameSpec& spec, const ShaftSlicing& slicing,
                         const ShaftInputs& in);

// --- Shared by the method files ----------------------------------------------

// The slice shaders' specialization constants (glsl/shafts_slice.frag):
// I_v's densities in the subtract methods' slices (FrameSpec::shaft_density;
// the full-volume baseline always takes the real density) and whether I_v
// includes g_view (FrameSpec::shaft_view_attenuation), and where each pixel
// samples the slabs (FrameSpec::slice_offsets). Taken when the pass is
// declared: they pick the pipeline (slice_pipeline).
struct SliceVariant {
  ShaftDensity density = ShaftDensity::Constant;
  bool view_attenuation = true;
  bool depth_tested = true;  // pipeline state: SliceInputs::depth is attached
  bool cull_mask = false;    // pipeline state: SliceInputs::cull_mask is attached instead
  // Interleaved slab offsets (FrameSpec::slice_offsets; subtract and
  // subtract32 only, whose shielded sum is blurred afterwards: the methods'
  // passes declare passes/shafts_blur.h when this is set).
  bool interleaved = false;
};

// The same inputs with ray ends and shadow map always present (a frame
// without terrain gets ray ends of -1 and a lit 1x1 shadow map).
struct SliceInputs {
  ImageHandle gsun_table, ray_end, shadow_map;
  // The slices' depth test (reverse-Z D32): the terrain's depth, or without
  // terrain a cleared one every slice passes; none where the slices draw into
  // a target of another size (a reduced shaft scale, passes/shafts_reduced.h).
  std::optional<ImageHandle> depth;
  // The subtract methods' cull mask (passes/shafts_cull.h, D32S8), tested
  // instead of `depth` when present.
  std::optional<ImageHandle> cull_mask;
  uint32_t stencil_step = 1;                      // its stencil reference per slab
  std::optional<ImageHandle> cloud_attenuation;   // with clouds
  std::optional<ImageHandle> cloud_view_moments;  // with clouds, for the slice methods
  ScatterVolume scatter_volume;                   // I_v's g_view; fullvolume's resolve
  SliceVariant variant;
};
// Declares the slice pass's inputs, in the slice shaders' binding order:
// the uniforms, g_sun, the shadow map, the ray ends, then with clouds G_p and
// the clouds' view moments, then the scattering volume's mean extinction
// (glsl/shafts_slice.frag). Every variant declares them all: a
// specialization constant folds a branch away, not the binding it reads.
// Also the cull mask, if any, as a read-only depth-stencil attachment, else
// the depth image, if any, as a read-only depth attachment.
void declare_slice_inputs(PassBuilder& b, const SliceInputs& in);
// The slice pipeline (shafts_slice.vert + `fragment_shader`, a variant of
// glsl/shafts_slice.frag; one colour attachment of `format` blended with
// `blend`), made on first use, with `variant` as the shaders' specialization
// constants (one pipeline per variant; glsl/shafts_slice.frag says why not
// uniforms).
const Pipeline& slice_pipeline(PassContext& ctx, const PassBindings& bind,
                               const char* fragment_shader, VkFormat format, Blend blend,
                               SliceVariant variant);
// Binds the inputs and draws every slice (one draw per slice, its polygon and
// plane in push constants, nearest first). `in.variant.cull_mask`: with the
// stencil reference of each slice's slab where the device exports stencil.
void draw_slices(PassContext& ctx, const Pipeline& pipe, const PassBindings& bind,
                 const std::vector<SlicePolygon>& polygons, const SliceInputs& in);
// Clamps hdr at zero and counts (glsl/shafts_clamp.comp).
ShaftResult shafts_clamp_pass(Graph& g, ImageHandle hdr, ImageHandle stats);

}  // namespace shafts
