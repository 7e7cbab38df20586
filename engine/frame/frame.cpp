#include "engine/frame/frame.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "engine/scene/shadow_fit.h"
#include "engine/scene/shaft_methods.h"
#include "passes/clouds.h"
#include "passes/epipolar.h"
#include "passes/gsun.h"
#include "passes/output.h"
#include "passes/scatter_volume.h"
#include "passes/shadow_map.h"
#include "passes/shafts.h"
#include "passes/shafts_cull.h"
#include "passes/sky.h"
#include "passes/terrain.h"

namespace shafts {

std::string gsun_key(const FrameSpec& s) {
  const AtmosphereParams& a = s.atmosphere;
  std::ostringstream o;
  o.precision(17);
  o << a.ground_radius << ' ' << a.top_radius << ' ' << a.rayleigh_scattering.x << ' '
    << a.rayleigh_scattering.y << ' ' << a.rayleigh_scattering.z << ' ' << a.rayleigh_scale_height
    << ' ' << a.mie_scattering << ' ' << a.mie_extinction << ' ' << a.mie_scale_height << ' '
    << a.sun_angular_radius;
  return o.str();
}

namespace {

// The camera's altitude and the sun's altitude above the camera's horizon, as
// the uniforms hold them (the dome's key reads them without the rest of the
// uniforms, whose shafts members need the frame's slicing).
struct Altitudes {
  float camera = 0, sun = 0;
};
Altitudes altitudes(const FrameSpec& s) {
  const double R = s.atmosphere.ground_radius;
  const glm::dvec3 pos = s.camera.position;
  glm::dvec3 up = glm::normalize(pos - glm::dvec3(0.0, -R, 0.0));
  glm::dvec3 sun = glm::normalize(s.sun_direction);
  return {float(altitude_of(pos, R)), float(std::asin(std::clamp(glm::dot(sun, up), -1.0, 1.0)))};
}

}  // namespace

std::string dome_key(const FrameSpec& s) {
  // §3: the dome changes only with the sun altitude and the viewpoint height
  // (and the medium); not with the camera's orientation or the sun's azimuth.
  const Altitudes a = altitudes(s);
  std::ostringstream o;
  o.precision(9);
  o << gsun_key(s) << " | " << a.camera << ' ' << a.sun;
  return o.str();
}

std::string shadow_map_key(const FrameSpec& s) {
  // The fit holds the sun direction and the terrain's bounds (shadow_fit.h);
  // the camera is not in it.
  const ShadowFit f = shadow_map_fit(s);
  std::ostringstream o;
  o.precision(17);
  o << s.shadow_map_size << " | " << f.anchor.x << ' ' << f.anchor.y << ' ' << f.anchor.z << " |";
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) o << ' ' << f.light_from_anchor[c][r];
  return o.str();
}

const PersistentImage& persistent_image(Persistent p) {
  // In the order of the enum. Each is left sampled by the passes that read it
  // last in a frame.
  static const std::array<PersistentImage, kPersistentCount> images = {{
      // Step 1, the g_sun table (passes/gsun.h), read by the sky's fragment shaders.
      {.desc = [](const FrameSpec&) { return gsun_table_desc(); },
       .key = gsun_key,
       .state = Access::SampledFragment},
      // Step 1, the sky dome (passes/sky.h), integrated from the g_sun table.
      {.desc = [](const FrameSpec&) { return sky_dome_desc("sky_dome_rayleigh"); },
       .key = dome_key,
       .state = Access::SampledFragment,
       .made_from = {Persistent::GsunTable}},
      {.desc = [](const FrameSpec&) { return sky_dome_desc("sky_dome_mie"); },
       .key = dome_key,
       .state = Access::SampledFragment,
       .made_from = {Persistent::GsunTable}},
      // Step 2, the shadow map (passes/shadow_map.h), drawn from the terrain.
      {.desc = [](const FrameSpec& s) { return shadow_map_desc(s.shadow_map_size); },
       .key = shadow_map_key,
       .state = Access::DepthSampledFragment},
      // Step 5, made from the shadow map for the shafts' compute passes: the
      // cull mask's min maps (passes/shafts_cull.h) and the epipolar trees'
      // block min/max map (passes/epipolar.h).
      {.desc = [](const FrameSpec& s) { return shadow_min_map_desc(1, s.shadow_map_size); },
       .key = shadow_map_key,
       .state = Access::SampledCompute,
       .made_from = {Persistent::ShadowMap}},
      {.desc = [](const FrameSpec& s) { return shadow_min_map_desc(2, s.shadow_map_size); },
       .key = shadow_map_key,
       .state = Access::SampledCompute,
       .made_from = {Persistent::ShadowMap}},
      {.desc = [](const FrameSpec& s) { return epipolar_minmax_desc(s.shadow_map_size); },
       .key = shadow_map_key,
       .state = Access::SampledCompute,
       .made_from = {Persistent::ShadowMap}},
  }};
  return images[size_t(p)];
}

double pre_exposure(const FrameSpec& s) {
  const AtmosphereParams& a = s.atmosphere;
  double sun = std::max({a.sun_irradiance.x, a.sun_irradiance.y, a.sun_irradiance.z, 1e-30});
  double g = std::clamp(a.mie_g, 0.0, 0.99999);
  // Cornette-Shanks at theta = 0: 3(1-g^2)/(8 pi (2+g^2)) * 2 / (1-g)^3.
  double peak =
      3.0 * (1 - g * g) / (8.0 * std::numbers::pi * (2 + g * g)) * 2.0 / std::pow(1 - g, 3);
  const double sky = 256.0 / (sun * std::max(1.0, peak / 4.0));
  // The sun's disc is ~1.5e4 I_s where a pixel resolves it (passes/sky.h),
  // past the 261 I_s this stores. The display needs less: the tonemap is
  // white from x = value * exposure = 64 on (glsl/tonemap.glsl), so the disc
  // is stored up to min(its brightest pixel, 64 / exposure) at least,
  // clamped beyond (SHAFTS_SUN_DISC_STORED_MAX, half of fp16's 65504): the
  // PNG is exact, and the EXR holds the disc's true radiance whenever the
  // exposure is low enough to show it (below ~0.004 for a resolved disc).
  // Storing 1.5e4 I_s at every exposure instead (pre-exposure 251 -> 2.25)
  // made dim frames subnormal in fp16: with the camera inside a cloud the
  // subtract methods lost the shafts (rel. RMSE 3.5e-5 -> 6.3e-4, the
  // shafts' whole effect).
  const double disc = std::min(sun_disc_pixel_peak(s), 64.0 / std::max(s.exposure, 1e-30));
  return disc > 0.0 ? std::min(sky, SHAFTS_SUN_DISC_STORED_MAX / disc) : sky;
}

gpu::FrameUniforms make_uniforms(const FrameSpec& s) { return make_uniforms(s, shaft_slicing(s)); }

gpu::FrameUniforms make_uniforms(const FrameSpec& s, const ShaftSlicing& slicing) {
  gpu::FrameUniforms u{};
  u.atmo = s.atmosphere.to_gpu();
  const double R = s.atmosphere.ground_radius;
  const glm::dvec3 pos = s.camera.position;
  glm::dvec3 up = glm::normalize(pos - glm::dvec3(0.0, -R, 0.0));
  const Altitudes altitude = altitudes(s);
  glm::dvec3 sun = glm::normalize(s.sun_direction);

  const glm::dmat4 vp = view_projection(s);
  u.view_proj = glm::mat4(vp);
  u.inv_view_proj = glm::mat4(glm::inverse(vp));
  u.camera_position = glm::vec3(pos);
  u.camera_altitude = altitude.camera;
  u.up = glm::vec3(up);
  u.sun_dir = glm::vec3(sun);
  u.sun_altitude = altitude.sun;
  u.output_size = glm::vec2(float(s.width), float(s.height));
  u.projection = s.projection == Projection::Fisheye ? SHAFTS_PROJECTION_FISHEYE
                                                     : SHAFTS_PROJECTION_PERSPECTIVE;
  u.exposure = float(s.exposure);
  u.pre_exposure = float(pre_exposure(s));
  u.light_view_proj = glm::mat4(shadow_fit(s));
  const double texel = shadow_map_fit(s).texel;
  u.terrain_albedo = float(s.terrain_albedo);
  u.terrain_ambient = float(s.terrain_ambient);
  u.shadow_texel = float(texel);
  u.surface_shadows = s.surface_shadows ? SHAFTS_SURFACE_SHADOWS_ON : SHAFTS_SURFACE_SHADOWS_OFF;
  u.sun_disc = s.sun_disc ? SHAFTS_SUN_DISC_ON : SHAFTS_SUN_DISC_OFF;
  u.scatter_volume_far = float(scatter_volume_far(s, slicing));
  set_cloud_uniforms(s, u);           // clouds (passes/clouds.h); zero without
  set_shaft_uniforms(s, slicing, u);  // shafts (passes/shafts.h); zero without
  return u;
}

FrameGraph build_frame(const FrameSpec& spec, const std::array<bool, kPersistentCount>& valid) {
  FrameGraph f;
  Graph& g = f.graph;
  std::vector<FormatOverride> overrides;
  for (const auto& [image, format] : spec.image_formats) overrides.push_back({image, format});
  g.set_format_overrides(std::move(overrides));  // before any image is declared
  // A persistent image (persistent_image) is imported with its contents when
  // they are valid; the step that makes it redraws it otherwise and, as every
  // step that changes its state, exports it in the state the next frame
  // imports it in (keep).
  auto persistent = [&](Persistent p) {
    const PersistentImage& decl = persistent_image(p);
    ImageHandle h = g.import_image(decl.desc(spec), {decl.state, valid[size_t(p)]});
    f.persistent_ids[size_t(p)] = h.id;
    return h;
  };
  auto keep = [&](Persistent p, ImageHandle h) { g.export_image(h, persistent_image(p).state); };
  ImageHandle gsun = persistent(Persistent::GsunTable);
  SkyDome dome{persistent(Persistent::DomeRayleigh), persistent(Persistent::DomeMie)};

  // Step 1: the sky. The table and the dome are recomputed only when stale.
  if (!valid[size_t(Persistent::GsunTable)]) {
    gsun = gsun_pass(g, gsun);
    keep(Persistent::GsunTable, gsun);
  }
  if (!valid[size_t(Persistent::DomeRayleigh)] || !valid[size_t(Persistent::DomeMie)]) {
    dome = sky_integrate_pass(g, gsun, dome);
    keep(Persistent::DomeRayleigh, dome.rayleigh);
    keep(Persistent::DomeMie, dome.mie);
  }
  ImageHandle hdr = g.create_image({"hdr", VK_FORMAT_R16G16B16A16_SFLOAT, ImageExtent::relative()});
  // The unshadowed scattering seen from the camera (passes/scatter_volume.h),
  // for the terrain's aerial perspective and the slices' I_v: declared where
  // it is first needed, and culled when nothing reads it.
  std::optional<ScatterVolume> scatter;
  auto volume = [&] {
    if (!scatter) scatter = scatter_volume_pass(g, gsun);
    return *scatter;
  };
  std::optional<ImageHandle> scene_depth;  // the terrain's depth, which hides clouds behind it
  ShaftInputs shaft_in;                    // step 5's inputs (passes/shafts.h)
  // The clouds' density (uploaded once per scene by the renderer) and their
  // attenuation buffer, declared before the terrain, whose surface reads G_p
  // (clouds' shadows on the ground); none of it in a frame without clouds.
  std::optional<ImageHandle> cloud_density, cloud_attenuation_buffer;
  if (spec.has_clouds()) {
    cloud_density =
        g.import_image(cloud_density_desc(*spec.scene->clouds), {Access::SampledFragment, true});
    f.cloud_density_id = cloud_density->id;
    cloud_attenuation_buffer = cloud_attenuation(g, spec, *cloud_density);
  }
  if (spec.has_terrain()) {
    // Steps 2-3: the shadow map, then the terrain with aerial perspective; the
    // sky then shades only the pixels the terrain left uncovered.
    // The shadow map is fitted to the terrain, not to the camera
    // (engine/scene/shadow_fit.h), so it is kept across frames and drawn only
    // when its key changes. It ends every frame in the state it is imported in
    // (exported even when only read: the ray march samples it from compute).
    // The mesh, uploaded once per scene by the renderer.
    const TerrainMesh terrain = terrain_import(g, *spec.scene->terrain);
    f.terrain_vertices_id = terrain.vertices.id;
    f.terrain_indices_id = terrain.indices.id;
    ImageHandle shadow = persistent(Persistent::ShadowMap);
    if (!valid[size_t(Persistent::ShadowMap)])
      shadow = shadow_map_pass(g, shadow, shadow_map_fit(spec), terrain);
    keep(Persistent::ShadowMap, shadow);
    const ScatterVolume aerial = volume();
    ImageHandle depth = g.create_image({"depth", VK_FORMAT_D32_SFLOAT, ImageExtent::relative()});
    TerrainOutputs t =
        terrain_pass(g, gsun, shadow, aerial, hdr, depth, terrain, cloud_attenuation_buffer,
                     terrain_camera(spec));  // its chunks culled to the camera
    if (spec.has_shafts()) shaft_in.ray_end = shafts_ray_end_pass(g, t.depth);  // before the sky
    hdr = sky_pass(g, dome, gsun, t.hdr, t.depth, spec.projection == Projection::Perspective);
    scene_depth = t.depth;
    shaft_in.depth = t.depth;
    shaft_in.shadow_map = shadow;
    if (shafts_cull_applies(spec)) {
      // The shadow map's min maps, for the slices' cull mask: kept with it.
      ShadowMinMaps m{persistent(Persistent::ShadowMin1), persistent(Persistent::ShadowMin2)};
      if (!valid[size_t(Persistent::ShadowMin1)] || !valid[size_t(Persistent::ShadowMin2)])
        m = shadow_min_maps_pass(g, shadow, m);
      keep(Persistent::ShadowMin1, m.min1);
      keep(Persistent::ShadowMin2, m.min2);
      shaft_in.shadow_min1 = m.min1;
      shaft_in.shadow_min2 = m.min2;
    }
    if (epipolar_trees_apply(spec)) {
      // The epipolar trees' block min/max map: kept with the shadow map.
      ImageHandle m = persistent(Persistent::EpipolarMinMax);
      if (!valid[size_t(Persistent::EpipolarMinMax)]) m = epipolar_minmax_pass(g, shadow, m);
      keep(Persistent::EpipolarMinMax, m);
      shaft_in.shadow_minmax = m;
    }
  } else {
    hdr = sky_pass(g, dome, gsun, hdr, std::nullopt, spec.projection == Projection::Perspective);
  }

  // Steps 4a-4b: the clouds over the sky and terrain, and the attenuation
  // buffer (G_p) the shafts read (declared above).
  if (spec.has_clouds()) {
    const ImageHandle density = *cloud_density;
    // The slice-based shafts also need the clouds' view transmittance (the
    // ray march, the froxels and the epipolar samples integrate it themselves).
    const bool view_moments = spec.has_shafts() && shaft_method_traits(spec.shaft_method).slices;
    CloudOutputs clouds = clouds_pass(g, spec, gsun, density, hdr, scene_depth, view_moments,
                                      cloud_attenuation_buffer);
    hdr = clouds.hdr;
    f.cloud_attenuation = clouds.attenuation;
    shaft_in.cloud_attenuation = clouds.attenuation;
    shaft_in.cloud_density = density;
    shaft_in.cloud_view_moments = clouds.view_moments;
  }

  // Step 5: shafts of light, only with an occluder (terrain or clouds).
  if (spec.has_shafts()) {
    shaft_in.hdr = hdr;
    shaft_in.gsun_table = gsun;
    shaft_in.scatter_volume = volume();
    shaft_in.dome = dome;
    f.slicing = shaft_slicing(spec);  // once per frame: the uniforms take it from here
    ShaftOutputs shafts = shafts_pass(g, spec, f.slicing, shaft_in);
    hdr = shafts.hdr;
    g.export_image(shafts.stats, Access::TransferSrc);
    f.shafts = true;
    f.shaft_stats = shafts.stats;
    f.shaft_coverage = shafts.coverage;
    f.shaft_fill = shafts.fill;
    f.shaft_slices = shafts.slices;
  }

  // Step 6: out of the offscreen buffer.
  ImageHandle ldr = g.create_image({"ldr", VK_FORMAT_R8G8B8A8_UNORM, ImageExtent::relative()});
  ldr = output_pass(g, hdr, ldr);
  g.export_image(hdr, Access::TransferSrc);
  g.export_image(ldr, Access::TransferSrc);
  f.hdr = hdr;
  f.ldr = ldr;
  return f;
}

}  // namespace shafts
