#include "engine/stability.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>

#include "engine/cli.h"
#include "engine/device.h"
#include "engine/renderer.h"

namespace shafts {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void sun_at(FrameSpec& s, double altitude_deg) {
  SunAngles a = sun_angles(s.sun_direction);
  s.sun_direction = sun_direction(altitude_deg * kDeg, a.azimuth);
}

}  // namespace

std::string frame_spec_problem(const FrameSpec& s) {
  const glm::dvec3 p = s.camera.position;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    return "the camera position is not finite";
  if (!(glm::length(s.sun_direction) > 0) || !std::isfinite(glm::length(s.sun_direction)))
    return "the sun direction is zero or not finite";
  double altitude = altitude_of(p, s.atmosphere.ground_radius);
  if (altitude < 0)
    return "the camera is " + std::to_string(-altitude) + " m below the ground sphere";
  if (s.has_terrain() && s.scene->terrain->heightmap) {
    if (auto h = s.scene->terrain->heightmap->height_at(p.x, p.z); h && p.y < *h)
      return "the camera (y = " + std::to_string(p.y) +
             " m) is under the terrain surface (y = " + std::to_string(*h) + " m there)";
  }
  return {};
}

std::vector<StabilityCase> stability_cases() {
  std::vector<StabilityCase> c;
  // Sun altitudes, the sun exactly behind and in front (the half-angle vector
  // of the slices degenerates for one of the two rules).
  for (double alt : {-5.0, -0.5, 0.0, 0.5, 2.0, 9.0, 45.0, 90.0})
    c.push_back(
        {"sun altitude " + std::to_string(int(std::round(alt * 10)) / 10.0).substr(0, 4) + " deg",
         "valley.gltf", [alt](FrameSpec& s) { sun_at(s, alt); }});
  {
    StabilityCase k = {"sun exactly behind the camera", "valley.gltf", [](FrameSpec& s) {
                         s.sun_direction = -glm::normalize(s.camera.forward);
                         if (s.sun_direction.y < 0)
                           s.sun_direction = glm::normalize(s.sun_direction * glm::dvec3(1, -1, 1));
                       }};
    c.push_back(k);
  }
  c.push_back({"sun exactly in front of the camera", "valley.gltf",
               [](FrameSpec& s) { s.sun_direction = glm::normalize(s.camera.forward); }});
  // Camera heights.
  c.push_back({"camera at 1 m", "valley.gltf", [](FrameSpec& s) {
                 auto h = s.scene->terrain->heightmap->height_at(s.camera.position.x,
                                                                 s.camera.position.z);
                 s.camera.position.y = (h ? *h : 0.0) + 1.0;
               }});
  {
    StabilityCase k = {"camera at 8 km", "valley.gltf",
                       [](FrameSpec& s) { s.camera.position.y = 8000; }};
    c.push_back(k);
  }
  {
    StabilityCase k = {"camera at 60 km (top of the atmosphere)", "valley.gltf",
                       [](FrameSpec& s) { s.camera.position.y = 60000; }};
    c.push_back(k);
  }
  c.push_back(
      {"camera at 200 km looking at the limb", "sky.gltf", [](FrameSpec& s) {
         s.camera = camera_looking_at({0, 200000, 0}, {0, 200000 - 30000, -1000000}, 60 * kDeg);
       }});
  c.push_back({"camera inside a cloud", "cumulus.gltf", [](FrameSpec& s) {
                 const CloudVolume& v = *s.scene->clouds;
                 // The densest voxel.
                 size_t best = 0;
                 for (size_t i = 0; i < v.density.size(); ++i)
                   if (v.density[i] > v.density[best]) best = i;
                 glm::dvec3 unit((best % v.dims.x + 0.5) / v.dims.x,
                                 ((best / v.dims.x) % v.dims.y + 0.5) / v.dims.y,
                                 (best / (size_t(v.dims.x) * v.dims.y) + 0.5) / v.dims.z);
                 s.camera.position = glm::dvec3(v.unit_cube_to_world * glm::dvec4(unit, 1.0));
               }});
  // Optical-depth extremes.
  for (double k : {0.0, 1e-6, 1e4})
    c.push_back({"cloud density x" + (k == 0  ? std::string("0")
                                      : k < 1 ? "1e-6"
                                              : "1e4"),
                 "cumulus.gltf", [k](FrameSpec& s) {
                   auto scene = std::make_shared<Scene>(*s.scene);
                   for (float& d : scene->clouds->density) d = float(d * k);
                   scene->clouds->density_scale *= k;
                   s.scene = scene;
                 }});
  c.push_back({"heavy haze (Mie x50)", "valley.gltf", [](FrameSpec& s) {
                 s.atmosphere.mie_scattering *= 50;
                 s.atmosphere.mie_extinction *= 50;
               }});
  c.push_back({"nearly clear air (x1e-3)", "valley.gltf", [](FrameSpec& s) {
                 s.atmosphere.rayleigh_scattering *= 1e-3;
                 s.atmosphere.mie_scattering *= 1e-3;
                 s.atmosphere.mie_extinction *= 1e-3;
               }});
  for (double g : {0.0, 0.76, 0.99, 0.999})
    c.push_back({"Mie g = " + std::to_string(g).substr(0, 5), "valley.gltf",
                 [g](FrameSpec& s) { s.atmosphere.mie_g = g; }});
  c.push_back({"sun irradiance 1e6 (fp16 overflow unless pre-exposed)", "valley.gltf",
               [](FrameSpec& s) { s.atmosphere.sun_irradiance *= 1e6; }});
  for (uint32_t n : {1u, 2u, 1024u})
    c.push_back(
        {"slices " + std::to_string(n), "valley.gltf", [n](FrameSpec& s) { s.shaft_slices = n; }});
  c.push_back({"shielded volume of zero size (sun at the zenith, flat view)", "valley.gltf",
               [](FrameSpec& s) {
                 s.sun_direction = {0, 1, 0};
               }});
  c.push_back({"terrain entirely in shadow (sun below the horizon)", "valley.gltf",
               [](FrameSpec& s) { sun_at(s, -3.0); }});
  c.push_back(
      {"scene 100 km from the origin (planet-scale coordinates)", "valley.gltf", [](FrameSpec& s) {
         // Terrain and camera moved 100 km along x: world positions are
         // large, and the ground sphere there is 0.8 km below y = 0.
         auto scene = std::make_shared<Scene>(*s.scene);
         const glm::dvec3 offset(100000, 0, 0);
         for (glm::vec3& p : scene->terrain->mesh.positions) p += glm::vec3(offset);
         if (scene->terrain->heightmap) scene->terrain->heightmap->origin.x += offset.x;
         s.scene = scene;
         s.camera.position += offset;
       }});
  {
    StabilityCase k = {"flat earth, homogeneous atmosphere (R = H = 1e9 m)", "valley.gltf",
                       [](FrameSpec& s) {
                         s.atmosphere.ground_radius = 1e9;
                         s.atmosphere.top_radius = 1e9 + 60000;
                         s.atmosphere.rayleigh_scale_height = 1e9;
                         s.atmosphere.mie_scale_height = 1e9;
                       }};
    c.push_back(k);
  }
  {
    StabilityCase k = {"output 1x1", "valley.gltf", [](FrameSpec& s) { s.width = s.height = 1; }};
    c.push_back(k);
  }
  StabilityCase big{"output 4096x4096", "valley.gltf",
                    [](FrameSpec& s) { s.width = s.height = 4096; }};
  big.slow = true;
  c.push_back(big);
  for (StabilityCase& k : c) {
    if (k.name == "slices 1" || k.name == "slices 2") {
      k.known_over_bound = {"fullvolume"};
      k.known_reason =
          "fullvolume with 1-2 slices through the whole view volume cannot sample the "
          "in-scattering (measured "
          "0.94 / 0.91); subtract keeps the analytic unshadowed part and is 0.12 off";
    }
  }
  return c;
}

std::vector<StabilityResult> run_stability_case(Renderer& r, const StabilityCase& c,
                                                const std::string& scenes_dir) {
  FrameSpec base;
  if (!c.scene.empty()) {
    base = spec_from_scene(std::make_shared<const Scene>(load_scene(scenes_dir + "/" + c.scene)));
  } else {
    base.camera.position = {0, 1.7, 0};
    base.sun_direction = sun_direction(30 * kDeg, 0);
  }
  base.width = 64;
  base.height = 36;
  c.modify(base);
  std::vector<StabilityResult> out;
  if (std::string problem = frame_spec_problem(base); !problem.empty()) {
    StabilityResult res;
    res.case_name = c.name;
    res.method = "(refused)";
    res.error = problem;
    out.push_back(res);
    return out;
  }
  FrameSpec ref = base;
  ref.shaft_method = ShaftMethod::RayMarch;
  ref.shaft_reference_steps = 512;
  int before = validation_message_count();
  ImageRGBA32F reference = r.render(ref).hdr;
  int ref_messages = validation_message_count() - before;
  for (ShaftMethod m : {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::FullVolume,
                        ShaftMethod::RayMarch}) {
    FrameSpec s = base;
    s.shaft_method = m;
    if (m == ShaftMethod::RayMarch) s.shaft_reference_steps = 128;
    StabilityResult res;
    res.case_name = c.name;
    res.method = shaft_method_name(m);
    before = validation_message_count();
    auto t0 = std::chrono::steady_clock::now();
    RenderResult img = r.render(s);
    res.wall_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    res.validation_messages =
        validation_message_count() - before + (m == ShaftMethod::Subtract ? ref_messages : 0);
    double se = 0, sr = 0;
    for (size_t i = 0; i < img.hdr.rgba.size(); ++i) {
      if (i % 4 == 3) continue;
      float v = img.hdr.rgba[i];
      if (!std::isfinite(v)) res.finite = false;
      if (v < 0) res.non_negative = false;
      double d = double(v) - reference.rgba[i];
      se += d * d;
      sr += double(reference.rgba[i]) * reference.rgba[i];
    }
    res.rel_rmse = !res.finite ? INFINITY : sr > 0 ? std::sqrt(se / sr) : std::sqrt(se);
    out.push_back(res);
  }
  return out;
}

int run_stability_command(const std::vector<std::string>& args) {
  cli::Command c{
      "stability", "Render every stability case with every method; print (and write) the table.",
      "",          0,
      {},          {}};
  std::string out, scenes_dir = "scenes";
  bool all = false;
  c.options.push_back({"--out", "", "FILE", "also write the markdown table there", "",
                       [&](const std::string& v) { out = v; }});
  c.options.push_back({"--scenes", "", "DIR", "where the sample scenes are", "scenes",
                       [&](const std::string& v) { scenes_dir = v; }});
  c.options.push_back({"--all", "", "", "include the slow cases (4096x4096)", "",
                       [&](const std::string&) { all = true; }});
  if (!cli::parse(c, args)) return 0;
  DeviceOptions d;
  d.validate = true;
  Renderer r(d);
  std::ostringstream md;
  md << "# Stability suite\n\nEvery case rendered by every shafts method at 64x36 (validation and "
        "synchronization "
        "validation on), checked for finite and non-negative radiance and compared with the "
        "ray-marched "
        "reference of the same case (512 steps): relative RMSE of linear radiance over the image. "
        "Regenerate: "
        "`./build/shafts stability --all --out bench/results/stability.md` (from the repository "
        "root).\n\n"
     << "| case | method | finite | ≥ 0 | validation | rel. RMSE vs reference | bound | wall ms | "
        "ok |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  int failures = 0;
  for (const StabilityCase& sc : stability_cases()) {
    if (sc.slow && !all) continue;
    for (const StabilityResult& res : run_stability_case(r, sc, scenes_dir)) {
      if (!res.error.empty()) {
        md << "| " << sc.name << " | refused | | | | " << res.error << " | | | yes |\n";
        continue;
      }
      bool known = std::find(sc.known_over_bound.begin(), sc.known_over_bound.end(), res.method) !=
                   sc.known_over_bound.end();
      bool ok = res.ok(sc.bound);
      failures += !ok && !known;
      md << "| " << sc.name << " | " << res.method << " | " << (res.finite ? "yes" : "NO") << " | "
         << (res.non_negative ? "yes" : "NO") << " | " << res.validation_messages << " | "
         << std::setprecision(3) << res.rel_rmse << " | " << sc.bound << " | " << std::fixed
         << std::setprecision(0) << res.wall_ms << std::defaultfloat << " | "
         << (ok ? "yes" : "**NO**") << " |\n";
    }
    std::cerr << "stability: " << sc.name << "\n";
  }
  std::cout << md.str();
  if (!out.empty())
    write_file_atomically(out,
                          std::span<const uint8_t>(
                              reinterpret_cast<const uint8_t*>(md.str().data()), md.str().size()),
                          "stability");
  return failures ? 1 : 0;
}

}  // namespace shafts
