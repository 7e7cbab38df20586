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
#include <vector>

#include "engine/graph/graph.h"
#include "engine/scene/frame_spec.h"
#include "glsl/shared_types.h"
#include "passes/shaft_slicing.h"

namespace shafts {

// Images that outlive a frame: the g_sun table, the sky dome, the terrain's
// shadow map, and what is made from the shadow map (the shaft slices' cull
// min maps, passes/shafts_cull.h, and the epipolar trees' block min/max map,
// passes/epipolar.h). In the order they are made: an image comes after those
// it is made from.
enum class Persistent {
  GsunTable,
  DomeRayleigh,
  DomeMie,
  ShadowMap,
  ShadowMin1,
  ShadowMin2,
  EpipolarMinMax,
  Count
};
constexpr size_t kPersistentCount = size_t(Persistent::Count);

// A persistent image, declared once (frame.cpp), for the step of build_frame
// that makes it and for the renderer that keeps it: its description at a
// frame's settings; the key its contents are reused on (kept while the key is
// unchanged); the state every frame leaves it in, which the next imports it
// in; and the persistent images it is made from, so that redrawing one of
// those makes it stale too. Its usage flags are the ones the graph derives
// from its uses (CompiledGraph), not chosen here.
struct PersistentImage {
  ImageDesc (*desc)(const FrameSpec&) = nullptr;
  std::string (*key)(const FrameSpec&) = nullptr;
  Access state = Access::None;
  std::vector<Persistent> made_from;
};
const PersistentImage& persistent_image(Persistent p);

// The keys: the g_sun table's depends on the atmosphere; the sky dome's also
// on the sun altitude and the viewpoint height; the shadow map's on its size
// and fit (the sun direction and the terrain's bounds, not the camera:
// engine/scene/shadow_fit.h). Which terrain the map was drawn from the
// renderer checks itself (by the scene it uploaded).
std::string gsun_key(const FrameSpec& s);
std::string dome_key(const FrameSpec& s);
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
  // The terrain's imported vertex and index buffers' ids (passes/terrain.h,
  // terrain_import; UINT32_MAX without terrain).
  uint32_t terrain_vertices_id = UINT32_MAX, terrain_indices_id = UINT32_MAX;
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

// Declares the paper's passes for `spec`. valid[p] says whether persistent
// image p already holds this frame's contents; then its pass is left out.
// Only what the scene needs is declared: no terrain, no shadow map or depth.
// The scene's terrain mesh and cloud density are imported (uploaded once per
// scene by the renderer, bound by the ids FrameGraph keeps).
FrameGraph build_frame(const FrameSpec& spec, const std::array<bool, kPersistentCount>& valid);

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
