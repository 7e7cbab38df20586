#include "engine/scene/frame_spec.h"

#include <cmath>

namespace shafts {

const char* shaft_density_name(ShaftDensity d) {
  return d == ShaftDensity::Local ? "local" : "constant";
}

std::optional<ShaftDensity> parse_shaft_density(std::string_view name) {
  for (ShaftDensity d : {ShaftDensity::Constant, ShaftDensity::Local})
    if (name == shaft_density_name(d)) return d;
  return std::nullopt;
}

const char* slice_offsets_name(SliceOffsets o) {
  return o == SliceOffsets::Interleaved ? "interleaved" : "midpoint";
}

std::optional<SliceOffsets> parse_slice_offsets(std::string_view name) {
  for (SliceOffsets o : {SliceOffsets::Midpoint, SliceOffsets::Interleaved})
    if (name == slice_offsets_name(o)) return o;
  return std::nullopt;
}

uint32_t* shaft_count(FrameSpec& spec, ShaftMethod method) {
  switch (shaft_method_traits(method).count) {
    case ShaftCount::Slices:
      return &spec.shaft_slices;
    case ShaftCount::MarchSteps:
      return &spec.shaft_reference_steps;
    case ShaftCount::GridDepth:
      return &spec.froxel_depth;
    case ShaftCount::LineSamples:
      return &spec.epipolar_samples;
    case ShaftCount::None:
      break;
  }
  return nullptr;
}

FrameSpec spec_from_scene(std::shared_ptr<const Scene> scene) {
  FrameSpec s;
  if (scene->camera) s.camera = *scene->camera;
  s.sun_direction = scene->sun.direction;
  s.atmosphere = scene->atmosphere;
  if (scene->settings.width) s.width = *scene->settings.width;
  if (scene->settings.height) s.height = *scene->settings.height;
  // Clouds (passes/clouds.h): slice count and the constant ambient term.
  if (scene->settings.cloud_slices) s.cloud_slices = *scene->settings.cloud_slices;
  if (scene->settings.ambient) s.cloud_ambient = *scene->settings.ambient;
  if (scene->settings.cloud_ambient) s.cloud_ambient = *scene->settings.cloud_ambient;
  if (scene->settings.terrain_ambient) s.terrain_ambient = *scene->settings.terrain_ambient;
  // Shafts (passes/shafts.h): the scene's method and slice count.
  if (scene->settings.shaft_slices) s.shaft_slices = *scene->settings.shaft_slices;
  if (scene->settings.method) {
    auto m = parse_shaft_method(*scene->settings.method);
    if (!m) {
      std::string known;  // "subtract, subtract32, ... or none"
      for (size_t i = 0; i < kShaftMethods.size(); ++i)
        known += (i == 0                          ? ""
                  : i + 1 == kShaftMethods.size() ? " or "
                                                  : ", ") +
                 std::string(shaft_method_name(kShaftMethods[i]));
      throw SceneError(scene->path, "scenes[0].extras.shafts.render.method",
                       "unknown shaft method '" + *scene->settings.method + "' (" + known + ")");
    }
    s.shaft_method = *m;
  }
  s.scene = std::move(scene);
  return s;
}

std::string shaft_scale_problem(const FrameSpec& s) {
  if (!(s.shaft_scale >= kMinShaftScale && s.shaft_scale <= 1.0))
    return "the shaft scale " + std::to_string(s.shaft_scale) + " is outside [" +
           std::to_string(kMinShaftScale) + ", 1]";
  // Refused rather than ignored: a reduced scale asked of a method that would
  // silently render at full resolution would make a bench row or a render
  // claim what it did not do (which methods take it: kShaftMethodTraits).
  if (s.shaft_scale < 1.0 && s.has_shafts() && !shaft_method_traits(s.shaft_method).reduced_scale) {
    std::vector<std::string> takers;
    for (const ShaftMethodTraits& t : kShaftMethodTraits)
      if (t.reduced_scale) takers.push_back(t.name);
    std::string list;
    for (size_t i = 0; i < takers.size(); ++i)
      list += (i == 0 ? "" : i + 1 == takers.size() ? " and " : ", ") + takers[i];
    return "a shaft scale below 1 is for the " + list + " methods only, not " +
           shaft_method_name(s.shaft_method);
  }
  return {};
}

std::string frame_spec_problem(const FrameSpec& s) {
  const glm::dvec3 p = s.camera.position;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    return "the camera position is not finite";
  if (!(glm::length(s.sun_direction) > 0) || !std::isfinite(glm::length(s.sun_direction)))
    return "the sun direction is zero or not finite";
  double altitude = altitude_of(p, s.atmosphere.ground_radius);
  if (altitude < 0)
    return "the camera is " + std::to_string(-altitude) + " m below the ground sphere";
  if (s.has_terrain()) {
    // The frame reads the terrain's stored bounds (the shadow-map fit, the
    // shafts' bound); a mesh built without them would give NaN fits.
    const TriangleMesh& m = s.scene->terrain->mesh;
    if (!m.positions.empty() && !(m.bounds.lo.x <= m.bounds.hi.x))
      return "the terrain mesh's bounds are not set (bounds_of its positions)";
    // The camera's pass culls the chunks by their boxes: boxes of a mesh
    // since moved would drop triangles the camera sees.
    uint64_t chunked = 0;
    for (const TerrainChunk& c : s.scene->terrain->chunks) {
      chunked += c.index_count;
      if (!(glm::all(glm::greaterThanEqual(c.bounds.lo, m.bounds.lo)) &&
            glm::all(glm::lessThanEqual(c.bounds.hi, m.bounds.hi))))
        return "the terrain's chunks are not of its mesh (chunk_terrain after changing the mesh)";
    }
    if (chunked && chunked != m.indices.size())
      return "the terrain's chunks do not cover its indices (chunk_terrain after changing the "
             "mesh)";
  }
  if (std::string p = shaft_scale_problem(s); !p.empty()) return p;
  if (s.froxel_depth < 1 || s.froxel_depth > kMaxFroxelDepth)
    return "the froxel depth " + std::to_string(s.froxel_depth) + " is outside [1, " +
           std::to_string(kMaxFroxelDepth) + "]";
  if (s.epipolar_samples < 2 || s.epipolar_samples > kMaxEpipolarSamples)
    return "the epipolar samples " + std::to_string(s.epipolar_samples) + " are outside [2, " +
           std::to_string(kMaxEpipolarSamples) + "]";
  if (s.has_terrain() && s.scene->terrain->heightmap) {
    if (auto h = s.scene->terrain->heightmap->height_at(p.x, p.z); h && p.y < *h)
      return "the camera (y = " + std::to_string(p.y) +
             " m) is under the terrain surface (y = " + std::to_string(*h) + " m there)";
  }
  return {};
}

glm::dmat4 view_projection(const FrameSpec& s) {
  glm::dmat4 view = view_matrix(s.camera);
  view[3] = glm::dvec4(0, 0, 0, 1);  // rotation only: positions are camera-relative
  const double aspect = double(s.width) / double(s.height);
  const double f = 1.0 / std::tan(s.camera.yfov * 0.5);
  const double n = s.camera.znear > 0 ? s.camera.znear : 0.1;
  glm::dmat4 proj(0.0);
  proj[0][0] = f / aspect;
  proj[1][1] = -f;
  proj[2][3] = -1.0;
  proj[3][2] = n;
  return proj * view;
}

}  // namespace shafts
