// The shaft methods (FrameSpec::shaft_method) and what each is made of, one
// row per method: a question about a method is a look-up in this table, not a
// list of the other methods' values, so a method that reuses existing passes
// is one row, and one with passes of its own is one row and one case in
// shafts_pass (passes/shafts.cpp).
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string_view>

namespace shafts {

// Shafts of light (paper §5, step 5; passes/shafts.h). `subtract` is the
// paper's method (the shielded sum in RGBA16F), `subtract32` the same with
// the shielded sum accumulated in fp32, `subtract_inplace` the paper's fp16
// blending straight into the buffer (a precision study:
// passes/shafts_subtract.h), `fullvolume` the Dobashi et al. 2002 baseline,
// `raymarch` the per-pixel fp32 reference, `froxel` the volumetric fog of
// current engines (a frustum-aligned grid, passes/froxel.h), `epipolar`
// epipolar sampling (ray-marched samples along lines through the sun's screen
// point, interpolated, passes/epipolar.h), `none` no shafts pass.
enum class ShaftMethod {
  None,
  Subtract,
  Subtract32,
  SubtractInPlace,
  FullVolume,
  RayMarch,
  Froxel,
  Epipolar
};

// The passes a method adds after those every method shares (shafts_pass,
// passes/shafts.cpp, one case each).
enum class ShaftPasses {
  None,         // no shafts pass
  ShieldedSum,  // the slices summed in an image of their own, then taken off the
                // buffer (passes/shafts_subtract.h; at a reduced scale
                // passes/shafts_reduced.h)
  InPlace,      // each slice reverse-subtracted straight into the buffer, then clamped
  FullVolume,   // the view volume's slices and their resolve (passes/shafts_fullvolume.h)
  RayMarch,     // passes/raymarch.h
  Froxel,       // passes/froxel.h
  Epipolar,     // passes/epipolar.h
};

// The count a method is drawn at (FrameSpec's field; shaft_count in
// frame_spec.h): what `render`, the bench's sweeps and the viewer's slider set.
enum class ShaftCount {
  None,         // no count: no shafts pass
  Slices,       // FrameSpec::shaft_slices, sampling slices (paper §5)
  MarchSteps,   // FrameSpec::shaft_reference_steps, steps along each ray
  GridDepth,    // FrameSpec::froxel_depth, the grid's cells along each ray
  LineSamples,  // FrameSpec::epipolar_samples, samples along each epipolar line
};

struct ShaftMethodTraits {
  ShaftMethod method;
  // As `--method`, a manifest's `method` and the bench's labels spell it.
  const char* name;
  // Draws sampling slices (paper §5): the frame slices the shadowed volume
  // (passes/shaft_slicing.h) and, with clouds, adds their view moments
  // (passes/clouds.h). The others integrate along each ray themselves.
  bool slices;
  // Its slabs span the whole view volume, spaced quadratically, and each
  // slice is the view volume's section, not the shielded bounds' (the
  // full-volume baseline: passes/shaft_slicing.h).
  bool whole_view_volume;
  // Accepts FrameSpec::shaft_scale below 1 (`--shaft-scale`): a separate
  // shielded sum, drawn smaller and upsampled (passes/shafts_reduced.h).
  bool reduced_scale;
  // Takes interleaved slab offsets (FrameSpec::slice_offsets), with the
  // depth-aware blur of its shielded sum (passes/shafts_blur.h) before the
  // sum is taken off the buffer.
  bool slab_offsets;
  // Its slices may be culled by the cull mask (passes/shafts_cull.h).
  bool cull_mask;
  ShaftPasses passes;
  // The shielded sum in RGBA32F, else RGBA16F (ShieldedSum, and the sum
  // of a reduced scale).
  bool fp32_sum;
  ShaftCount count;
  // What the viewer's method list calls it.
  const char* label;
};

// In the order help texts and messages list the methods.
// clang-format off
inline constexpr std::array<ShaftMethodTraits, 8> kShaftMethodTraits = {{
  //  method                        name                slices whole_view reduced offsets cull   passes                    fp32_sum count                    label
    {ShaftMethod::Subtract,         "subtract",         true,  false,     true,   true,   true,  ShaftPasses::ShieldedSum, false, ShaftCount::Slices,      "subtract (paper, fp16)"},
    {ShaftMethod::Subtract32,       "subtract32",       true,  false,     true,   true,   true,  ShaftPasses::ShieldedSum, true,  ShaftCount::Slices,      "subtract (fp32)"},
    // Blends each slice straight into the buffer: no sum to upsample or blur.
    {ShaftMethod::SubtractInPlace,  "subtract_inplace", true,  false,     false,  false,  true,  ShaftPasses::InPlace,     false, ShaftCount::Slices,      "subtract in place (fp16 blending)"},
    // The baseline as published (Dobashi et al. 2002): midpoints, full size,
    // every slab of the view volume.
    {ShaftMethod::FullVolume,       "fullvolume",       true,  true,      false,  false,  false, ShaftPasses::FullVolume,  false, ShaftCount::Slices,      "full volume (Dobashi 2002)"},
    // The reference, at full resolution by definition.
    {ShaftMethod::RayMarch,         "raymarch",         false, false,     false,  false,  false, ShaftPasses::RayMarch,    false, ShaftCount::MarchSteps,  "ray march (reference)"},
    {ShaftMethod::Froxel,           "froxel",           false, false,     false,  false,  false, ShaftPasses::Froxel,      false, ShaftCount::GridDepth,   "froxels (volumetric fog)"},
    {ShaftMethod::Epipolar,         "epipolar",         false, false,     false,  false,  false, ShaftPasses::Epipolar,    false, ShaftCount::LineSamples, "epipolar sampling"},
    {ShaftMethod::None,             "none",             false, false,     false,  false,  false, ShaftPasses::None,        false, ShaftCount::None,        "none"},
}};
// clang-format on

// Every method, in the table's order.
inline constexpr std::array<ShaftMethod, kShaftMethodTraits.size()> kShaftMethods = [] {
  std::array<ShaftMethod, kShaftMethodTraits.size()> out{};
  for (size_t i = 0; i < out.size(); ++i) out[i] = kShaftMethodTraits[i].method;
  return out;
}();

constexpr const ShaftMethodTraits& shaft_method_traits(ShaftMethod m) {
  for (const ShaftMethodTraits& t : kShaftMethodTraits)
    if (t.method == m) return t;
  throw std::logic_error("shaft_method_traits: a method without a row in kShaftMethodTraits");
}

constexpr const char* shaft_method_name(ShaftMethod m) { return shaft_method_traits(m).name; }

constexpr std::optional<ShaftMethod> parse_shaft_method(std::string_view name) {
  for (const ShaftMethodTraits& t : kShaftMethodTraits)
    if (name == t.name) return t.method;
  return std::nullopt;
}

}  // namespace shafts
