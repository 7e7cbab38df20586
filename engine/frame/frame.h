// What a frame is made of: the settings that decide it (FrameSpec), the
// uniforms every pass sees, and the render graph that the paper's steps
// declare for it. Building the graph needs no device (pipelines are made when
// the passes are recorded), so `shafts graph` and the CPU tests can print and
// check the frame of any scene.
#pragma once
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "engine/graph/graph.h"
#include "engine/scene/frame_spec.h"
#include "glsl/shared_types.h"
#include "passes/shaft_slicing.h"

namespace shafts {

// Images that outlive a frame: the g_sun table (depends on the atmosphere),
// the sky dome (depends also on the sun altitude and the viewpoint height)
// and the terrain's shadow map (depends on the terrain, the sun direction and
// the map's size, not on the camera: engine/scene/shadow_fit.h).
// ShadowMin1/2: the shadow map's min maps for the shaft slices' cull mask
// (passes/shafts_cull.h), kept on the shadow map's key.
enum class Persistent {
  GsunTable,
  DomeRayleigh,
  DomeMie,
  ShadowMap,
  ShadowMin1,
  ShadowMin2,
  EpipolarMinMax,  // the epipolar trees' block min/max map (passes/epipolar.h), the same key
  Count
};
constexpr size_t kPersistentCount = size_t(Persistent::Count);
const char* persistent_name(Persistent p);

// Cache keys: a persistent image is reused while its key is unchanged.
std::string gsun_key(const FrameSpec& s);
std::string dome_key(const FrameSpec& s);
// The shadow map's key holds its size and fit; which terrain it was drawn from
// the renderer checks itself (by the scene it uploaded).
std::string shadow_map_key(const FrameSpec& s);

struct FrameGraph {
  Graph graph{"frame"};
  ImageHandle hdr, ldr;
  // Which graph image is which persistent image (by image id; UINT32_MAX for
  // one the frame does not declare, e.g. the shadow map without terrain).
  std::array<uint32_t, kPersistentCount> persistent_ids = [] {
    std::array<uint32_t, kPersistentCount> ids;
    ids.fill(UINT32_MAX);
    return ids;
  }();
  // Clouds (passes/clouds.h): the imported density texture's image id
  // (UINT32_MAX without clouds) and the attenuation buffer.
  uint32_t cloud_density_id = UINT32_MAX;
  ImageHandle cloud_attenuation;
  // Shafts (passes/shafts.h): whether the pass is in the graph, its
  // statistics image (clamped pixels per 8x8 tile, read back by the
  // renderer) and the slices' coverage of the view volume.
  bool shafts = false;
  ImageHandle shaft_stats;
  double shaft_coverage = 0, shaft_fill = 0;
  uint32_t shaft_slices = 0;  // slices drawn (0 for raymarch)
  // The frame's slicing (passes/shaft_slicing.h), computed once: the shafts
  // pass and the uniforms (make_uniforms) both use it. Empty without shafts.
  ShaftSlicing slicing;
};

struct TerrainBuffers;

// Declares the paper's passes for `spec`. valid[p] says whether persistent
// image p already holds this frame's contents; then its pass is left out.
// Only what the scene needs is declared: no terrain, no shadow map or depth.
// `terrain` (the uploaded mesh) is used when the passes are recorded; it may be
// null when the graph is only printed.
FrameGraph build_frame(const FrameSpec& spec, const std::array<bool, kPersistentCount>& valid,
                       const TerrainBuffers* terrain = nullptr);

gpu::FrameUniforms make_uniforms(const FrameSpec& spec);
// The same with the frame's slicing (FrameGraph::slicing) instead of computing it again.
gpu::FrameUniforms make_uniforms(const FrameSpec& spec, const ShaftSlicing& slicing);

// The factor radiance is stored with in the RGBA16F images (shared_types.h,
// pre_exposure): 256 over a bound on the brightest sky radiance, which is the sun's
// irradiance times the Mie phase peak over its value at g = 0.8 (~4).
// Values from 6e-5/256 up to 65504/256 of that bound keep full fp16 precision.
// When the sun's disc may be in view it is lower where the exposure asks for
// more than that of the disc (frame.cpp says how much is stored).
double pre_exposure(const FrameSpec& spec);

}  // namespace shafts
