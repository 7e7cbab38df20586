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

#include "engine/core/atmosphere.h"
#include "engine/graph/graph.h"
#include "engine/scene/camera.h"
#include "engine/scene/scene.h"
#include "glsl/shared_types.h"

namespace shafts {

enum class Projection { Perspective, Fisheye };

// Shafts of light (paper §5, step 5; passes/shafts.h). `subtract` is the
// paper's method (the shielded sum in RGBA16F), `subtract32` the same with
// the shielded sum accumulated in fp32, `subtract_inplace` the paper's fp16
// blending straight into the buffer (a precision study:
// passes/shafts_subtract.h), `fullvolume` the Dobashi et al. 2002 baseline,
// `raymarch` the per-pixel fp32 reference, `none` no shafts pass.
enum class ShaftMethod { None, Subtract, Subtract32, SubtractInPlace, FullVolume, RayMarch };
// Every method, in the order help texts and messages list them.
inline constexpr std::array<ShaftMethod, 6> kShaftMethods = {
    ShaftMethod::Subtract,   ShaftMethod::Subtract32, ShaftMethod::SubtractInPlace,
    ShaftMethod::FullVolume, ShaftMethod::RayMarch,   ShaftMethod::None};
const char* shaft_method_name(ShaftMethod m);
std::optional<ShaftMethod> parse_shaft_method(std::string_view name);
// I_v of eq. 7: at a constant density (the paper) or at the sample's altitude.
enum class ShaftDensity { Constant, Local };
// "constant" / "local", as `--shaft-density` and a manifest spell them.
const char* shaft_density_name(ShaftDensity d);
std::optional<ShaftDensity> parse_shaft_density(std::string_view name);

struct FrameSpec {
  uint32_t width = 640, height = 480;
  Projection projection = Projection::Perspective;
  Camera camera;                      // position, orientation, yfov
  glm::dvec3 sun_direction{0, 1, 0};  // unit, toward the sun
  double exposure = 8.0;              // multiplies linear radiance before the tonemap (PNG only)
  AtmosphereParams atmosphere;
  // The scene's geometry and media; none: the sky alone.
  std::shared_ptr<const Scene> scene;
  double terrain_albedo = 0.18;  // Lambertian albedo of the terrain
  double ambient = 0.12;         // skylight on the terrain, as a fraction of the sun's irradiance
  uint32_t shadow_map_size = 2048;
  bool surface_shadows = true;  // off: the terrain is lit as if nothing shadowed it (tests)
  bool has_terrain() const { return scene && scene->terrain; }
  // Clouds (paper §4.2, passes/clouds.h). Slices: the scene's cloud_slices,
  // else the paper's 83. Ambient: the scene's `ambient`, else 1: the paper's
  // constant multiple-scattering term (§7) as the fraction of the sunlight
  // reaching a cloud point that it scatters again isotropically (inside a
  // thick cloud the diffuse light is of the order of the direct sunlight).
  uint32_t cloud_slices = 83;
  double cloud_ambient = 1.0;
  // Clouds are sliced for a perspective view only (the fisheye's hemisphere
  // of rays cannot cross one set of planes in one order): none in a fisheye.
  bool has_clouds() const {
    return scene && scene->clouds && projection == Projection::Perspective;
  }
  // Shafts (paper §5, passes/shafts.h): method and slice count from the
  // scene's `method` / `shaft_slices`, else subtract with the paper's 83;
  // the command line overrides both. The rest are the knobs the issue's
  // decisions are measured with (tests): whether I_v includes g_view, which
  // density it assumes (unset altitude: the rule in passes/shafts.cpp), and
  // the reference's march steps.
  ShaftMethod shaft_method = ShaftMethod::Subtract;
  uint32_t shaft_slices = 83;
  bool shaft_view_attenuation = true;
  ShaftDensity shaft_density = ShaftDensity::Constant;
  std::optional<double> shaft_density_altitude;  // m above the ground sphere
  uint32_t shaft_reference_steps = 512;
  // The shafts pass is declared only with an occluder, in a perspective view.
  bool has_shafts() const {
    return shaft_method != ShaftMethod::None && (has_terrain() || has_clouds()) &&
           projection == Projection::Perspective;
  }
};

// A frame for `scene` as the scene file describes it (camera, sun, medium,
// output size); command-line overrides are applied by the caller afterwards.
FrameSpec spec_from_scene(std::shared_ptr<const Scene> scene);

// Images that outlive a frame: the g_sun table (depends on the atmosphere)
// and the sky dome (depends also on the sun altitude and the viewpoint height).
enum class Persistent { GsunTable, DomeRayleigh, DomeMie, Count };
constexpr size_t kPersistentCount = size_t(Persistent::Count);
const char* persistent_name(Persistent p);

// Cache keys: a persistent image is reused while its key is unchanged.
std::string gsun_key(const FrameSpec& s);
std::string dome_key(const FrameSpec& s);

struct FrameGraph {
  Graph graph{"frame"};
  ImageHandle hdr, ldr;
  // Which graph image is which persistent image (by image id).
  std::array<uint32_t, kPersistentCount> persistent_ids{};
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
};

struct TerrainBuffers;

// Declares the paper's passes for `spec`. valid[p] says whether persistent
// image p already holds this frame's contents; then its pass is left out.
// Only what the scene needs is declared: no terrain, no shadow map or depth.
// `terrain` (the uploaded mesh) is used when the passes are recorded; it may be
// null when the graph is only printed.
FrameGraph build_frame(const FrameSpec& spec, const std::array<bool, kPersistentCount>& valid,
                       const TerrainBuffers* terrain = nullptr);

// The sun's orthographic view-projection (camera-relative world -> clip,
// depth 0 nearest the sun) fitted to the terrain in view: the terrain's box in
// light space, its x/y clipped to the light-space box of the view frustum (up
// to the farthest terrain corner), its depth range all of the terrain (every
// caster). Identity without terrain.
glm::dmat4 shadow_fit(const FrameSpec& spec);

gpu::FrameUniforms make_uniforms(const FrameSpec& spec);

// The factor radiance is stored with in the RGBA16F images (shared_types.h,
// params.x): 256 over a bound on the brightest sky radiance, which is the sun's
// irradiance times the Mie phase peak over its value at g = 0.8 (~4).
// Values from 6e-5/256 up to 65504/256 of that bound keep full fp16 precision.
double pre_exposure(const FrameSpec& spec);

// Altitude above the ground sphere of a world position, without cancellation
// (|p - c|^2 - R^2 formed from the coordinates, c = (0, -R, 0)).
double altitude_of(const glm::dvec3& p, double ground_radius);

}  // namespace shafts
