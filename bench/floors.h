// `shafts bench --floors`: this device's floors, measured with small
// dedicated passes (glsl/floor_*): what the cheapest version of each kind of
// work the frame does costs here, per fragment or per triangle, so that each
// pass of the bench can be set against the floor of the work it does.
//
//   fill          one full-screen triangle, a constant RGBA16F colour (floor_fill.frag)
//   blend         kBlendLayers full-screen triangles, additive RGBA16F blending
//   shadow fetch  one shadow compare (shadow_compare sampler) per fragment
//   volume fetch  one filtered RGBA16F 3D-texture fetch per fragment
//   depth fill    kBlendLayers full-screen triangles, depth only, no fragment shader
//   triangles     a grid of small triangles, depth only, less their fragments
//                 at the depth-fill floor
//
// The per-pass model (pass_floor) is built from these and said there.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/vk/device.h"
#include "engine/vk/gpu_timer.h"

namespace shafts {

struct FloorMeasure {
  std::string name;  // "fill", "blend", "shadow fetch", "volume fetch", "depth fill", "triangles"
  std::string what;  // one line: what the pass does
  std::string unit;  // "fragment" or "triangle"
  // Per frame: fragments or triangles, from the pass's counters where the
  // device counts them (counted_as says which count), else from the draw's
  // geometry (counted false, counted_as "not counted").
  int64_t units = 0;
  bool counted = false;
  std::string counted_as = "not counted";  // "fragments shaded", "fragments written", "triangles"
  std::vector<double> ns;                  // per counted frame: the pass's GPU time / units, in ns
};

struct Floors {
  std::vector<FloorMeasure> measures;
  uint32_t width = 0, height = 0;
  // The median ns per unit of the named floor; nullopt when not measured.
  std::optional<double> median_ns(const std::string& name) const;
};

// Renders the floor passes for warmup + frames frames at width x height (the
// last warm-up frame counts fragments, the counted ones are timed without
// queries, as the bench's configurations are).
Floors measure_floors(Device& device, uint32_t width, uint32_t height, int warmup, int frames);

// The fragments of a depth-only pass (no fragment shader): the invocations
// where the driver counts them (Mesa 22's lavapipe does), else the samples
// past the depth test (Mesa 25 counts no invocation where no shader runs);
// -1 where neither was counted.
int64_t depth_only_fragments(const PassCounters& counters);

// A pass's floor: the least its work can cost on this device, from its
// counters and the floors (see the model at pass_floor in floors.cpp).
struct PassFloor {
  double ms = 0;
  std::string model;  // which floors, e.g. "fragments x (blend + volume fetch - fill)"
};
std::optional<PassFloor> pass_floor(const Floors& floors, const std::string& pass,
                                    const PassCounters& counters);

}  // namespace shafts
