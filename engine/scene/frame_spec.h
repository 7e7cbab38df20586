// The settings that decide a frame (FrameSpec): size, projection, camera,
// sun, medium, the scene's geometry and media, and the paper's knobs (shaft
// method, slice counts, ambient terms). Plain data below the passes: every
// pass reads it, and the frame above them (engine/frame/frame.h) turns it into
// a render graph.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/core/atmosphere.h"
#include "engine/scene/camera.h"
#include "engine/scene/scene.h"
#include "engine/scene/shaft_methods.h"

namespace shafts {

enum class Projection { Perspective, Fisheye };

// I_v of eq. 7: at a constant density (the paper) or at the sample's altitude.
enum class ShaftDensity { Constant, Local };
// "constant" / "local", as `--shaft-density` and a manifest spell them.
const char* shaft_density_name(ShaftDensity d);
std::optional<ShaftDensity> parse_shaft_density(std::string_view name);

// Where each pixel samples a slice's slab (FrameSpec::slice_offsets):
// "midpoint" / "interleaved", as `--slice-offsets` and a manifest spell them.
enum class SliceOffsets { Midpoint, Interleaved };
const char* slice_offsets_name(SliceOffsets o);
std::optional<SliceOffsets> parse_slice_offsets(std::string_view name);

// The smallest FrameSpec::shaft_scale: below it a reduced texel covers more
// than 8 x 8 pixels, past what the upsample's 2 x 2 taps can follow.
inline constexpr double kMinShaftScale = 0.125;
// The largest FrameSpec::froxel_depth (five 3D images of the grid's size,
// 16 bytes a texel: at 640 x 480 and 512 cells, 200 MB).
inline constexpr uint32_t kMaxFroxelDepth = 512;
// The largest FrameSpec::epipolar_samples (six RGBA32F images of 512 lines
// of them: at 2048, 100 MB).
inline constexpr uint32_t kMaxEpipolarSamples = 2048;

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
  // Skylight on the terrain, as a fraction of the sun's irradiance (the
  // scene's `terrain_ambient`, else this).
  double terrain_ambient = 0.12;
  uint32_t shadow_map_size = 2048;
  bool surface_shadows = true;  // off: the terrain is lit as if nothing shadowed it (tests)
  // Off (`--sun-disc off`): the sky without the sun's disc (passes/sky.h).
  // The bench and the stability table turn it off: their image-wide relative
  // errors would be swamped by the disc's pixels, 1e2-1e4 times the sky's,
  // which every method draws alike.
  bool sun_disc = true;
  bool has_terrain() const { return scene && scene->terrain; }
  // Clouds (paper §4.2, passes/clouds.h). Slices: the scene's cloud_slices,
  // else the paper's 83. Ambient: the scene's `cloud_ambient` (or its older
  // name `ambient`), else 1: the paper's
  // constant multiple-scattering term (§7) as the fraction of the sunlight
  // reaching a cloud point that it scatters again isotropically (inside a
  // thick cloud the diffuse light is of the order of the direct sunlight).
  uint32_t cloud_slices = 83;
  double cloud_ambient = 1.0;
  // Clouds are sliced in a perspective view and ray-marched per pixel in a
  // fisheye (passes/clouds.h).
  bool has_clouds() const { return scene && scene->clouds; }
  // Shafts (paper §5, passes/shafts.h): method and slice count from the
  // scene's `method` / `shaft_slices`, else subtract with the paper's 83;
  // the command line overrides both. The rest are the knobs the physics
  // decisions are measured with (tests): whether I_v includes g_view, which
  // density it assumes (unset altitude: the rule in passes/shafts.cpp), and
  // the reference's march steps.
  ShaftMethod shaft_method = ShaftMethod::Subtract;
  uint32_t shaft_slices = 83;
  bool shaft_view_attenuation = true;
  // I_v at the real density by default (from the camera's scattering volume,
  // passes/scatter_volume.h, as fast as the constant density and without its
  // bias; passes/README.md, "The camera's scattering volume"); the bench measures the
  // paper's constant density unless told otherwise.
  ShaftDensity shaft_density = ShaftDensity::Local;
  std::optional<double> shaft_density_altitude;  // m above the ground sphere
  uint32_t shaft_reference_steps = 512;
  // The froxel method's cells along each view ray (passes/froxel.h; the
  // default from the measured error and cost at passes/froxel.cpp).
  uint32_t froxel_depth = 32;
  // The epipolar method's samples along each line (passes/epipolar.h; the
  // default from the measured error and cost at passes/epipolar.cpp).
  uint32_t epipolar_samples = 128;
  // Its marches classified by 1D min/max trees of the shadow map along each
  // line (passes/epipolar.h), or (the default: on lavapipe the trees cost
  // what they save, measured at passes/epipolar.cpp) tested at every step.
  bool epipolar_trees = false;
  // The subtract methods' slices at this fraction of the output's width and
  // height (1: full resolution; 0.5: a quarter of the fragments), brought back
  // to full resolution by a depth-aware upsample (passes/shafts_reduced.h).
  // Only `subtract` and `subtract32` take a scale below 1 (frame_spec_problem).
  double shaft_scale = 1.0;
  // The subtract methods' slices tested against a cull mask of where shadow
  // may be (passes/shafts_cull.h), so lit fragments are not shaded. The same
  // image either way; off only to measure what it saves.
  bool shaft_cull = true;
  // Where the subtract methods' slices sample their slab: at per-pixel
  // offsets from a fixed 4 x 4 pattern, then blurred with depth awareness
  // (passes/shafts_blur.h; the slice bands become a fine noise the blur
  // removes), or at the slab's middle as the paper does.
  SliceOffsets slice_offsets = SliceOffsets::Interleaved;
  // The shafts pass is declared only with an occluder, in a perspective view.
  // Render graph experiments (engine/graph/graph.h): format overrides
  // (image name, format name as `--image-format NAME=FORMAT` gives them) and
  // whether transient images share memory by lifetime (`--aliasing`).
  std::vector<std::pair<std::string, std::string>> image_formats;
  bool aliasing = true;
  bool has_shafts() const {
    return shaft_method != ShaftMethod::None && (has_terrain() || has_clouds()) &&
           projection == Projection::Perspective;
  }
  // Every field alike (the scene by identity): the viewer's test of whether
  // the view changed, which a new field cannot be left out of.
  bool operator==(const FrameSpec&) const = default;
};

// The field that holds the count `method` is drawn at (ShaftMethodTraits::count);
// none for the method none.
uint32_t* shaft_count(FrameSpec& spec, ShaftMethod method);
inline uint32_t shaft_count(const FrameSpec& spec, ShaftMethod method) {
  uint32_t* n = shaft_count(const_cast<FrameSpec&>(spec), method);
  return n ? *n : 0;
}

// A frame for `scene` as the scene file describes it (camera, sun, medium,
// output size); command-line overrides are applied by the caller afterwards.
FrameSpec spec_from_scene(std::shared_ptr<const Scene> scene);

// Problems that make a frame meaningless, found before anything is rendered
// (e.g. the camera under the terrain): empty when the spec is fine.
std::string frame_spec_problem(const FrameSpec& spec);
// The part of frame_spec_problem about shaft_scale (its range, and a scale
// below 1 only with the subtract methods), for the command line to name it.
std::string shaft_scale_problem(const FrameSpec& spec);

// The camera-relative view-projection of the frame (world - camera -> clip):
// reverse-Z with an infinite far plane, depth = znear / distance (1 at the
// near plane, 0 at infinity); Vulkan's clip y points down. The uniforms'
// view_proj is this matrix in float.
glm::dmat4 view_projection(const FrameSpec& spec);

}  // namespace shafts
