#include "engine/frame/frame.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "passes/clouds.h"
#include "passes/gsun.h"
#include "passes/output.h"
#include "passes/shadow_map.h"
#include "passes/shafts.h"
#include "passes/sky.h"
#include "passes/terrain.h"

namespace shafts {

const char* shaft_method_name(ShaftMethod m) {
  switch (m) {
    case ShaftMethod::None:
      return "none";
    case ShaftMethod::Subtract:
      return "subtract";
    case ShaftMethod::Subtract32:
      return "subtract32";
    case ShaftMethod::SubtractInPlace:
      return "subtract_inplace";
    case ShaftMethod::FullVolume:
      return "fullvolume";
    case ShaftMethod::RayMarch:
      return "raymarch";
  }
  return "?";
}

std::optional<ShaftMethod> parse_shaft_method(std::string_view name) {
  for (ShaftMethod m : kShaftMethods)
    if (name == shaft_method_name(m)) return m;
  return std::nullopt;
}

const char* shaft_density_name(ShaftDensity d) {
  return d == ShaftDensity::Local ? "local" : "constant";
}

std::optional<ShaftDensity> parse_shaft_density(std::string_view name) {
  for (ShaftDensity d : {ShaftDensity::Constant, ShaftDensity::Local})
    if (name == shaft_density_name(d)) return d;
  return std::nullopt;
}

const char* persistent_name(Persistent p) {
  switch (p) {
    case Persistent::GsunTable:
      return "gsun_table";
    case Persistent::DomeRayleigh:
      return "sky_dome_rayleigh";
    case Persistent::DomeMie:
      return "sky_dome_mie";
    case Persistent::Count:
      break;
  }
  return "?";
}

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

std::string dome_key(const FrameSpec& s) {
  // §3: the dome changes only with the sun altitude and the viewpoint height
  // (and the medium); not with the camera's orientation or the sun's azimuth.
  gpu::FrameUniforms u = make_uniforms(s);
  std::ostringstream o;
  o.precision(9);
  o << gsun_key(s) << " | " << u.camera.w << ' ' << u.sun_dir.w;
  return o.str();
}

double altitude_of(const glm::dvec3& p, double R) {
  double d2_minus_R2 = p.x * p.x + p.z * p.z + p.y * (2.0 * R + p.y);
  double d = std::sqrt(p.x * p.x + p.z * p.z + (p.y + R) * (p.y + R));
  return d2_minus_R2 / (d + R);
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

glm::dmat4 shadow_fit(const FrameSpec& s) {
  if (!s.has_terrain()) return glm::dmat4(1.0);
  const auto& pos = s.scene->terrain->mesh.positions;
  const glm::dvec3 cam = s.camera.position;
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : pos) {
    lo = glm::min(lo, glm::dvec3(p) - cam);
    hi = glm::max(hi, glm::dvec3(p) - cam);
  }
  // Light view: looking along -sun from the camera-relative origin.
  glm::dvec3 l = glm::normalize(s.sun_direction);
  glm::dvec3 helper = std::abs(l.y) < 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  glm::dvec3 x = glm::normalize(glm::cross(helper, l));
  glm::dvec3 y = glm::cross(l, x);
  auto to_light = [&](glm::dvec3 p) {
    return glm::dvec3(glm::dot(p, x), glm::dot(p, y), glm::dot(p, l));
  };
  glm::dvec3 tlo(1e300), thi(-1e300);
  double far = 0;
  for (int i = 0; i < 8; ++i) {
    glm::dvec3 c((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    far = std::max(far, glm::length(c));
    glm::dvec3 t = to_light(c);
    tlo = glm::min(tlo, t);
    thi = glm::max(thi, t);
  }
  // The view frustum up to the farthest terrain corner, in light space.
  if (s.projection == Projection::Perspective) {
    glm::dvec3 f = s.camera.forward, u = s.camera.up, r = glm::normalize(glm::cross(f, u));
    double ty = std::tan(s.camera.yfov * 0.5), tx = ty * double(s.width) / double(s.height);
    glm::dvec3 flo = to_light(glm::dvec3(0)), fhi = flo;
    for (int i = 0; i < 4; ++i) {
      glm::dvec3 d = f + r * ((i & 1) ? tx : -tx) + u * ((i & 2) ? ty : -ty);
      glm::dvec3 t = to_light(d * (far / glm::length(d)) * 1.0);
      flo = glm::min(flo, t);
      fhi = glm::max(fhi, t);
      // Points along the edge nearer than `far` are inside the box already.
    }
    tlo.x = std::max(tlo.x, flo.x);
    tlo.y = std::max(tlo.y, flo.y);
    thi.x = std::min(thi.x, fhi.x);
    thi.y = std::min(thi.y, fhi.y);
    if (!(tlo.x < thi.x && tlo.y < thi.y)) {  // terrain not in view: any valid box
      tlo.x = tlo.y = -1;
      thi.x = thi.y = 1;
    }
  }
  // Orthographic: light x/y -> [-1, 1], depth 0 at the sun side (largest dot with l).
  glm::dmat4 m(1.0);
  for (int k = 0; k < 3; ++k) {
    m[k][0] = x[k];
    m[k][1] = y[k];
    m[k][2] = l[k];
  }
  glm::dmat4 ortho(1.0);
  ortho[0][0] = 2.0 / (thi.x - tlo.x);
  ortho[3][0] = -(thi.x + tlo.x) / (thi.x - tlo.x);
  ortho[1][1] = 2.0 / (thi.y - tlo.y);
  ortho[3][1] = -(thi.y + tlo.y) / (thi.y - tlo.y);
  double margin = 1.0;  // metres, so the nearest caster is not clipped
  ortho[2][2] = -1.0 / (thi.z - tlo.z + 2 * margin);
  ortho[3][2] = (thi.z + margin) / (thi.z - tlo.z + 2 * margin);
  return ortho * m;
}

double pre_exposure(const FrameSpec& s) {
  const AtmosphereParams& a = s.atmosphere;
  double sun = std::max({a.sun_irradiance.x, a.sun_irradiance.y, a.sun_irradiance.z, 1e-30});
  double g = std::clamp(a.mie_g, 0.0, 0.99999);
  // Cornette-Shanks at theta = 0: 3(1-g^2)/(8 pi (2+g^2)) * 2 / (1-g)^3.
  double peak =
      3.0 * (1 - g * g) / (8.0 * std::numbers::pi * (2 + g * g)) * 2.0 / std::pow(1 - g, 3);
  return 256.0 / (sun * std::max(1.0, peak / 4.0));
}

gpu::FrameUniforms make_uniforms(const FrameSpec& s) {
  gpu::FrameUniforms u{};
  u.atmo = s.atmosphere.to_gpu();
  const double R = s.atmosphere.ground_radius;
  const glm::dvec3 pos = s.camera.position;
  glm::dvec3 up = glm::normalize(pos - glm::dvec3(0.0, -R, 0.0));
  double altitude = altitude_of(pos, R);
  glm::dvec3 sun = glm::normalize(s.sun_direction);

  // Camera-relative view-projection (world - camera), reverse-Z with an
  // infinite far plane: depth = znear / distance, 1 at the near plane, 0 at
  // infinity. Vulkan's clip y points down.
  glm::dmat4 view = view_matrix(s.camera);
  view[3] = glm::dvec4(0, 0, 0, 1);  // rotation only: positions are camera-relative
  double aspect = double(s.width) / double(s.height);
  double f = 1.0 / std::tan(s.camera.yfov * 0.5);
  double n = s.camera.znear > 0 ? s.camera.znear : 0.1;
  glm::dmat4 proj(0.0);
  proj[0][0] = f / aspect;
  proj[1][1] = -f;
  proj[2][3] = -1.0;
  proj[3][2] = n;
  glm::dmat4 vp = proj * view;
  u.view_proj = glm::mat4(vp);
  u.inv_view_proj = glm::mat4(glm::inverse(vp));
  u.camera = glm::vec4(glm::vec3(pos), float(altitude));
  u.up = glm::vec4(glm::vec3(up), 0.f);
  u.sun_dir = glm::vec4(glm::vec3(sun), float(std::asin(std::clamp(glm::dot(sun, up), -1.0, 1.0))));
  u.output_ = glm::vec4(float(s.width), float(s.height),
                        s.projection == Projection::Fisheye ? float(SHAFTS_PROJECTION_FISHEYE)
                                                            : float(SHAFTS_PROJECTION_PERSPECTIVE),
                        float(s.exposure));
  u.params = glm::vec4(float(pre_exposure(s)), 0.f, 0.f, 0.f);
  u.light_view_proj = glm::mat4(shadow_fit(s));
  double texel = 0;
  if (s.has_terrain())
    texel = 2.0 / (double(glm::dmat4(u.light_view_proj)[0][0]) * s.shadow_map_size);
  u.terrain = glm::vec4(float(s.terrain_albedo), float(s.ambient), float(texel),
                        s.surface_shadows ? 1.f : 0.f);
  set_cloud_uniforms(s, u);  // clouds (passes/clouds.h); zero without
  set_shaft_uniforms(s, u);  // shafts (passes/shafts.h); zero without
  return u;
}

FrameGraph build_frame(const FrameSpec& spec, const std::array<bool, kPersistentCount>& valid,
                       const TerrainBuffers* terrain) {
  FrameGraph f;
  Graph& g = f.graph;
  auto persistent = [&](Persistent p, ImageDesc desc) {
    // A persistent image ends every frame sampled by fragment shaders, which is
    // the state the next frame imports it in.
    ImageHandle h = g.import_image(std::move(desc), {Access::SampledFragment, valid[size_t(p)]});
    f.persistent_ids[size_t(p)] = h.id;
    return h;
  };
  ImageHandle gsun = persistent(Persistent::GsunTable, gsun_table_desc());
  SkyDome dome{persistent(Persistent::DomeRayleigh, sky_dome_desc("sky_dome_rayleigh")),
               persistent(Persistent::DomeMie, sky_dome_desc("sky_dome_mie"))};

  // Step 1: the sky. The table and the dome are recomputed only when stale.
  if (!valid[size_t(Persistent::GsunTable)]) {
    gsun = gsun_pass(g, gsun);
    g.export_image(gsun, Access::SampledFragment);
  }
  if (!valid[size_t(Persistent::DomeRayleigh)] || !valid[size_t(Persistent::DomeMie)]) {
    dome = sky_integrate_pass(g, gsun, dome);
    g.export_image(dome.rayleigh, Access::SampledFragment);
    g.export_image(dome.mie, Access::SampledFragment);
  }
  ImageHandle hdr = g.create_image({"hdr", VK_FORMAT_R16G16B16A16_SFLOAT, ImageExtent::relative()});
  std::optional<ImageHandle> scene_depth;  // the terrain's depth, which hides clouds behind it
  ShaftInputs shaft_in;                    // step 5's inputs (passes/shafts.h)
  if (spec.has_terrain()) {
    // Steps 2-3: the shadow map, then the terrain with aerial perspective; the
    // sky then shades only the pixels the terrain left uncovered.
    ImageHandle shadow = g.create_image(shadow_map_desc(spec.shadow_map_size));
    shadow = shadow_map_pass(g, shadow, terrain);
    ImageHandle depth = g.create_image({"depth", VK_FORMAT_D32_SFLOAT, ImageExtent::relative()});
    TerrainOutputs t = terrain_pass(g, gsun, shadow, hdr, depth, terrain);
    if (spec.has_shafts()) shaft_in.ray_end = shafts_ray_end_pass(g, t.depth);  // before the sky
    hdr = sky_pass(g, dome, t.hdr, t.depth);
    scene_depth = t.depth;
    shaft_in.shadow_map = shadow;
  } else {
    hdr = sky_pass(g, dome, hdr);
  }

  // Steps 4a-4b: the clouds over the sky and terrain, and the attenuation
  // buffer (G_p) the shafts read. The density texture is uploaded once per
  // scene by the renderer and imported here.
  if (spec.has_clouds()) {
    ImageHandle density =
        g.import_image(cloud_density_desc(*spec.scene->clouds), {Access::SampledFragment, true});
    f.cloud_density_id = density.id;
    // The slice-based shafts also need the clouds' view transmittance (the
    // ray march integrates it itself).
    const bool view_moments = spec.has_shafts() && spec.shaft_method != ShaftMethod::RayMarch;
    CloudOutputs clouds = clouds_pass(g, spec, gsun, density, hdr, scene_depth, view_moments);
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
    shaft_in.dome = dome;
    ShaftOutputs shafts = shafts_pass(g, spec, shaft_in);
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
