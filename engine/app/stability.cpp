#include "engine/app/stability.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <span>
#include <sstream>
#include <stdexcept>

#include "engine/app/cli.h"
#include "engine/core/host.h"
#include "engine/frame/renderer.h"
#include "engine/vk/device.h"
#include "git_commit.h"

namespace shafts {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void sun_at(FrameSpec& s, double altitude_deg) {
  SunAngles a = sun_angles(s.sun_direction);
  s.sun_direction = sun_direction(altitude_deg * kDeg, a.azimuth);
}

// The camera turned to `pitch_deg` above the horizon (no roll), keeping its
// heading: forward and up stay unit and orthogonal to rounding.
void pitch_camera(FrameSpec& s, double pitch_deg) {
  const glm::dvec3 y(0, 1, 0);
  glm::dvec3 h = s.camera.forward - glm::dot(s.camera.forward, y) * y;
  h = glm::normalize(h);
  const double p = pitch_deg * kDeg;
  s.camera.forward = std::cos(p) * h + std::sin(p) * y;
  s.camera.up = std::cos(p) * y - std::sin(p) * h;
}

// The terrain's highest point (world y).
double terrain_top(const FrameSpec& s) { return s.scene->terrain->mesh.bounds.hi.y; }

// "The sun is exactly at `sign` x forward": empty when dot(sun, forward) is
// sign within 1e-12 (both normalised).
std::string sun_exactly_along_forward(const FrameSpec& s, double sign) {
  double d = glm::dot(glm::normalize(s.sun_direction), glm::normalize(s.camera.forward));
  if (std::abs(d - sign) <= 1e-12) return {};
  std::ostringstream o;
  o << std::setprecision(17) << "dot(sun, forward) = " << d << ", not " << sign;
  return o.str();
}

// A method's bounds, one table of (case name, bound) for every case it is
// stated for, written into `member` of each named case's bounds. A name that
// no case has is a mistake in the table (a renamed case), not a case to skip.
void set_bounds(std::vector<StabilityCase>& cases,
                std::span<const std::pair<const char*, double>> table,
                double StabilityBounds::*member) {
  for (const auto& [name, bound] : table) {
    auto k = std::find_if(cases.begin(), cases.end(),
                          [&](const StabilityCase& x) { return x.name == name; });
    if (k == cases.end()) throw std::logic_error(std::string("no stability case named ") + name);
    k->bounds.*member = bound;
  }
}

}  // namespace

double StabilityBounds::of(const std::string& method) const {
  if (method == "subtract") return subtract;
  if (method == "subtract32") return std::isnan(subtract32) ? subtract : subtract32;
  if (method == "fullvolume") return fullvolume;
  if (method == "raymarch") return raymarch;
  if (method == "froxel") return froxel;
  if (method == "epipolar") return epipolar;
  return NAN;
}

std::vector<StabilityCase> stability_cases() {
  // Bounds: relative RMSE against the 512-step ray march, per method family
  // (StabilityBounds: subtract [subtract32], fullvolume, raymarch at 128
  // steps). Each is the value measured by `shafts stability` at 64x36 on
  // lavapipe (commit and date: bench/results/stability.md), times 1.5-2,
  // rounded up to two significant digits; the measured values are in the
  // comment at the case.
  std::vector<StabilityCase> c;
  auto add = [&](std::string name, std::string scene, std::function<void(FrameSpec&)> modify,
                 StabilityBounds b) -> StabilityCase& {
    StabilityCase k;
    k.name = std::move(name);
    k.scene = std::move(scene);
    k.modify = std::move(modify);
    k.bounds = b;
    return c.emplace_back(std::move(k));
  };
  // A parameter swept over values, each with its bounds.
  struct Sweep {
    double value;
    StabilityBounds b;
  };
  // Sun altitudes. Measured subtract / subtract32 / fullvolume / raymarch:
  for (const Sweep& a : {
           // measured 0 / 0 / 0.000606 / 0; shafts' effect 0
           Sweep{-5.0, {1e-06, 0.00091, 1e-06}},
           // measured 0.0478 / 0.0486 / 0.0103 / 0.000532; shafts' effect 0.17
           Sweep{-0.5, {0.085, 0.016, 0.0008}},
           // measured 0.09 / 0.0907 / 0.0163 / 0.000767; shafts' effect 0.333
           Sweep{0.0, {0.15, 0.025, 0.0012}},
           // measured 0.129 / 0.128 / 0.0184 / 0.000801; shafts' effect 0.436
           Sweep{0.5, {0.2, 0.028, 0.0013}},
           // measured 0.163 / 0.162 / 0.0238 / 0.00102; shafts' effect 0.525
           Sweep{2.0, {0.25, 0.036, 0.0016}},
           // measured 0.034 / 0.0338 / 0.0179 / 0.000497; shafts' effect 0.136
           Sweep{9.0, {0.051, 0.027, 0.00075}},
           // measured 0.000118 / 0.000118 / 0.000901 / 5.8e-05; shafts' effect 0.000125
           Sweep{45.0, {0.00018, 0.0014, 8.7e-05}},
           // measured 0 / 0 / 0.000501 / 0; shafts' effect 0
           Sweep{90.0, {1e-06, 0.00076, 1e-06}},
       }) {
    std::ostringstream name;
    name << "sun altitude " << std::fixed << std::setprecision(1) << a.value << " deg";
    add(
        name.str(), "valley.gltf", [alt = a.value](FrameSpec& s) { sun_at(s, alt); }, a.b);
  }
  // The sun exactly behind and exactly in front of the camera: the half-angle
  // vector of the slices degenerates (passes/shafts.h: n = forward then). The
  // valley camera looks 3 deg up, so behind it the sun would be below the
  // horizon: the camera is pitched 4 deg down and the sun put at -forward,
  // 4 deg up. In front: the scene's camera, the sun at +forward, 3 deg up.
  add("sun exactly behind the camera", "valley.gltf",
      [](FrameSpec& s) {
        pitch_camera(s, -4.0);
        s.sun_direction = -s.camera.forward;
      },
      // measured 0.00142 / 0.00143 / 0.00319 / 0.00016; shafts' effect 0.0078.
      // The slice methods' 0.000885 with the slabs' midpoints rose to 0.00142
      // with interleaved offsets: at 64 x 36 the blur's 5 pixels smooth the
      // shafts' edges (at 384 x 216 they are closer to the reference; tests/
      // shafts_test.cpp, ShaftInterleavedSlices*).
      {0.0022, 0.0049, 0.00021})
      .check = [](const FrameSpec& s) {
    if (!(s.sun_direction.y > 0)) return std::string("the sun is not above the horizon");
    return sun_exactly_along_forward(s, -1.0);
  };
  add("sun exactly in front of the camera", "valley.gltf",
      // measured 0.169 / 0.167 / 0.0265 / 0.00124; shafts' effect 0.539
      [](FrameSpec& s) { s.sun_direction = s.camera.forward; }, {0.26, 0.04, 0.0019})
      .check = [](const FrameSpec& s) {
    if (!(s.sun_direction.y > 0)) return std::string("the sun is not above the horizon");
    return sun_exactly_along_forward(s, 1.0);
  };
  // Camera heights.
  add("camera at 1 m", "valley.gltf",
      [](FrameSpec& s) {
        auto h = s.scene->terrain->heightmap->height_at(s.camera.position.x, s.camera.position.z);
        s.camera.position.y = (h ? *h : 0.0) + 1.0;
      },
      // measured 0.0556 / 0.0552 / 0.0195 / 0.000696; shafts' effect 0.19
      {0.083, 0.03, 0.0011});
  add("camera at 8 km", "valley.gltf", [](FrameSpec& s) { s.camera.position.y = 8000; },
      // measured 0.00199 / 0.00199 / 0.00398 / 4.84e-05; shafts' effect 0.00627
      {0.003, 0.006, 7.3e-05});
  add("camera at 60 km (top of the atmosphere)", "valley.gltf",
      // measured 0 / 0 / 0.00808 / 0; shafts' effect 0
      [](FrameSpec& s) { s.camera.position.y = 60000; }, {1e-06, 0.013, 1e-06});
  // In space over the valley: 200 km above the ground sphere and 400 km from
  // the terrain (30 km across, around the origin), looking between the
  // terrain and the limb with both in the vertical field of view, so the
  // terrain is in view and every shafts method runs.
  add("camera at 200 km looking at the terrain and the limb", "valley.gltf",
      [](FrameSpec& s) {
        const double R = s.atmosphere.ground_radius, h = 200000, d = 400000;
        const glm::dvec3 centre(0, -R, 0);
        const glm::dvec3 p(0, std::sqrt((R + h) * (R + h) - d * d) - R, d);
        const glm::dvec3 up = glm::normalize(p - centre);
        const glm::dvec3 to_terrain = glm::normalize(-p);
        const glm::dvec3 level = glm::normalize(to_terrain - glm::dot(to_terrain, up) * up);
        const double dip = std::acos(R / (R + h));  // of the limb below the local horizon
        const glm::dvec3 limb = std::cos(dip) * level - std::sin(dip) * up;
        const double between = std::acos(glm::dot(limb, to_terrain));
        s.camera =
            camera_looking_at(p, p + 1e5 * glm::normalize(limb + to_terrain), between + 8 * kDeg);
      },
      // measured 0.00117 / 0.00117 / 0.0211 / 2.07e-05; shafts' effect 0.00133
      // (subtract's bound: half that effect, a known defect below).
      {0.00066, 0.031, 3e-05})
      .check = [](const FrameSpec& s) {
    double a = altitude_of(s.camera.position, s.atmosphere.ground_radius);
    if (std::abs(a - 200000) > 1) return "the camera is at " + std::to_string(a) + " m";
    return std::string();
  };
  add("camera inside a cloud", "cumulus.gltf",
      [](FrameSpec& s) {
        const CloudVolume& v = *s.scene->clouds;
        // The densest voxel.
        size_t best = 0;
        for (size_t i = 0; i < v.density.size(); ++i)
          if (v.density[i] > v.density[best]) best = i;
        glm::dvec3 unit((best % v.dims.x + 0.5) / v.dims.x,
                        ((best / v.dims.x) % v.dims.y + 0.5) / v.dims.y,
                        (best / (size_t(v.dims.x) * v.dims.y) + 0.5) / v.dims.z);
        s.camera.position = glm::dvec3(v.unit_cube_to_world * glm::dvec4(unit, 1.0));
      },
      // measured 0.000972 / 0.000979 / 0.000666 / 2.03e-05; shafts' effect 0.00174.
      // The densest voxel lies 350 m deep in a saturated core, where the
      // clouds' view transmittance from two
      // moments (glsl/cloud_view_moments.glsl) lets the slices remove 1.5x
      // what the shadows do (effect 0.00266 against 0.00174): a harder case,
      // not a looser bound for the same one.
      {0.0015, 0.001, 3.4e-05});
  // Optical-depth extremes.
  struct Density {
    double k;
    const char* name;
    StabilityBounds b;
  };
  for (const Density& d : {
           // measured 0.00711 / 0.00708 / 0.00816 / 0.000329; shafts' effect 0.0228
           Density{0.0, "0", {0.011, 0.013, 0.0005}},
           // measured 0.00666 / 0.00664 / 0.0081 / 0.000325; shafts' effect 0.0229
           Density{1e-6, "1e-6", {0.012, 0.013, 0.00049, 0.01}},
           // measured 0.238 / 0.241 / 0.0419 / 0.0302; shafts' effect 0.493
           Density{1e4, "1e4", {0.37, 0.063, 0.046}},
       })
    add(
        std::string("cloud density x") + d.name, "cumulus.gltf",
        [k = d.k](FrameSpec& s) {
          auto scene = std::make_shared<Scene>(*s.scene);
          for (float& v : scene->clouds->density) v = float(v * k);
          scene->clouds->density_scale *= k;
          s.scene = scene;
        },
        d.b);
  add("heavy haze (Mie x50)", "valley.gltf",
      [](FrameSpec& s) {
        s.atmosphere.mie_scattering *= 50;
        s.atmosphere.mie_extinction *= 50;
      },
      // measured 0.0124 / 0.0126 / 0.00912 / 0.000194; shafts' effect 0.0291
      {0.02, 0.014, 0.0003});
  add("nearly clear air (x1e-3)", "valley.gltf",
      [](FrameSpec& s) {
        s.atmosphere.rayleigh_scattering *= 1e-3;
        s.atmosphere.mie_scattering *= 1e-3;
        s.atmosphere.mie_extinction *= 1e-3;
      },
      // measured 0.000421 / 0.000419 / 0.000565 / 7.43e-05; shafts' effect 0.00171
      {0.0011, 0.00085, 0.00012});
  for (const Sweep& m : {
           // measured 0.00767 / 0.00759 / 0.00907 / 0.000263; shafts' effect 0.049
           Sweep{0.0, {0.012, 0.014, 0.0004}},
           // measured 0.0336 / 0.0334 / 0.0181 / 0.000508; shafts' effect 0.133
           Sweep{0.76, {0.051, 0.028, 0.00077}},
           // measured 0.000562 / 0.000563 / 0.00129 / 7.21e-06; shafts' effect 0.00195
           Sweep{0.99, {0.00086, 0.002, 1.1e-05}},
           // measured 1.46e-05 / 1.37e-05 / 0.000801 / 7.46e-07; shafts' effect 0.000129
           Sweep{0.999, {2.1e-05, 0.0013, 1.2e-06}},
       })
    add(
        "Mie g = " + std::to_string(m.value).substr(0, 5), "valley.gltf",
        [g = m.value](FrameSpec& s) { s.atmosphere.mie_g = g; }, m.b);
  add("sun irradiance 1e6 (fp16 overflow unless pre-exposed)", "valley.gltf",
      // measured 0.034 / 0.0338 / 0.0179 / 0.000497; shafts' effect 0.136
      [](FrameSpec& s) { s.atmosphere.sun_irradiance *= 1e6; }, {0.051, 0.027, 0.00075});
  for (const Sweep& n : {
           // measured 0.0989 / 0.0989 / 0.872 / 0.000497; shafts' effect 0.136
           Sweep{1, {0.15, 0.068, 0.00075}},
           // measured 0.0971 / 0.0971 / 0.798 / 0.000497; shafts' effect 0.136
           Sweep{2, {0.15, 0.068, 0.00075}},
           // measured 0.0357 / 0.0337 / 0.00132 / 0.000497; shafts' effect 0.136
           Sweep{1024, {0.051, 0.002, 0.00075}},
       })
    add(
        "slices " + std::to_string(uint32_t(n.value)), "valley.gltf",
        [n = uint32_t(n.value)](FrameSpec& s) { s.shaft_slices = n; }, n.b);
  // A shielded volume of zero size with the terrain and the shafts pass
  // present: the camera 100 m above the terrain's highest point, looking up
  // so steeply that the lowest edge of the view is above the horizon. No
  // view ray can then cross a shadow (sunlight comes from above the
  // terrain), the bound of passes/shafts.h (under the highest point) misses
  // the view volume, and the slice methods draw nothing.
  StabilityCase& empty =
      add("shielded volume of zero size (looking up above the terrain)", "valley.gltf",
          [](FrameSpec& s) {
            s.camera.position.y = terrain_top(s) + 100;
            pitch_camera(s, s.camera.yfov / 2 / kDeg + 10);
          },
          // measured 0 / 0 / 0.000411 / 0; shafts' effect 0
          {1e-06, 0.00062, 1e-06});
  empty.empty_shielded_volume = true;
  empty.check = [](const FrameSpec& s) {
    if (!(s.camera.position.y > terrain_top(s)))
      return std::string("the camera is not above the terrain");
    // The lowest view direction (bottom edge, no roll) must rise.
    if (!(std::asin(s.camera.forward.y) - s.camera.yfov / 2 > 0))
      return std::string("the view reaches below the horizon");
    return std::string();
  };
  add("terrain entirely in shadow (sun below the horizon)", "valley.gltf",
      // measured 0 / 0 / 0.000477 / 0; shafts' effect 0
      [](FrameSpec& s) { sun_at(s, -3.0); }, {1e-06, 0.00072, 1e-06});
  add("scene 100 km from the origin (planet-scale coordinates)", "valley.gltf",
      [](FrameSpec& s) {
        // Terrain and camera moved 100 km along x: world positions are
        // large, and the ground sphere there is 0.8 km below y = 0.
        auto scene = std::make_shared<Scene>(*s.scene);
        const glm::dvec3 offset(100000, 0, 0);
        for (glm::vec3& p : scene->terrain->mesh.positions) p += glm::vec3(offset);
        scene->terrain->mesh.bounds = bounds_of(scene->terrain->mesh.positions);
        chunk_terrain(*scene->terrain);
        if (scene->terrain->heightmap) scene->terrain->heightmap->origin.x += offset.x;
        s.scene = scene;
        s.camera.position += offset;
      },
      // measured 0.0271 / 0.027 / 0.0183 / 0.000422; shafts' effect 0.115
      {0.041, 0.028, 0.00064});
  add("flat earth, homogeneous atmosphere (R = H = 1e9 m)", "valley.gltf",
      [](FrameSpec& s) {
        s.atmosphere.ground_radius = 1e9;
        s.atmosphere.top_radius = 1e9 + 60000;
        s.atmosphere.rayleigh_scale_height = 1e9;
        s.atmosphere.mie_scale_height = 1e9;
      },
      // measured 1.62e-04 / 1.60e-04 / 0.0138 / 5.46e-06; shafts' effect 0.00155.
      // The slice methods' 4.44e-05 with the slabs' midpoints rose to 1.62e-04
      // with interleaved offsets, as in "sun exactly behind the camera".
      {2.4e-04, 0.021, 8.1e-06});
  add("output 1x1", "valley.gltf", [](FrameSpec& s) { s.width = s.height = 1; },
      // measured 0.0804 / 0.0766 / 0.041 / 0.00381; shafts' effect 0.571
      {0.12, 0.062, 0.0058});
  add("output 4096x4096", "valley.gltf", [](FrameSpec& s) { s.width = s.height = 4096; },
      // measured 0.0355 / 0.0353 / 0.0195 / 0.000589; shafts' effect 0.144 (max
      // error 0.072 / 0.072 / 0.065 / 0.0057); the whole `stability --all` took 26 min
      // on the first machine, 4 min on the 2026-12-24 one; the 64x36 bounds of the same frame
      // (sun 9.0 deg) hold, at 1.27-1.44x the measured values
      {0.051, 0.027, 0.00075})
      .slow = true;
  // Known defects: a method over any sensible bound. The bound there is half
  // the shafts' whole effect on the image (the reference against the frame
  // without shafts): an error at that effect or above renders no shafts at all.
  auto known = [&](const std::string& name, std::vector<std::string> methods, std::string why) {
    for (StabilityCase& k : c)
      if (k.name == name) {
        k.known_over_bound = std::move(methods);
        k.known_reason = std::move(why);
        return;
      }
    throw std::logic_error("no stability case named " + name);
  };
  known("slices 1", {"fullvolume"},
        "fullvolume with 1 slice through the whole view volume cannot sample the in-scattering: "
        "measured 0.872 against a shafts' effect of 0.136 (bound 0.068); subtract keeps the "
        "analytic unshadowed part and is 0.0989 off");
  known("slices 2", {"fullvolume"},
        "fullvolume with 2 slices through the whole view volume cannot sample the "
        "in-scattering: measured 0.798 against a shafts' effect of 0.136 (bound 0.068); "
        "subtract is 0.0971 off");
  known("camera at 200 km looking at the terrain and the limb", {"subtract", "subtract32"},
        "from 200 km the terrain is 6 x 3 pixels at 64x36, each ~4 km across, and its "
        "shadows vary from pixel to pixel; the interleaved offsets' 5-pixel blur spreads "
        "them over the whole terrain and the sky beside it: measured 0.00117 / 0.00117 "
        "against a shafts' effect of 0.00133 (bound 0.00066), the same at 83, 256 and 1024 "
        "slices (0.00117, 0.00117, 0.00117: a bias of the blur, not sampling), while the "
        "slabs' midpoints (--slice-offsets midpoint) give 0.00024 at 83 and 7.6e-5 at 256; "
        "a blur that skips taps across the terrain's edge still gives 0.00106. What would "
        "fix it: no blur where the shafts vary at the pixel's scale (the midpoints are "
        "that case), or more pixels on the terrain. The "
        "froxels (0.0206: 99% of it on pixels no shadow reaches, their leak under the "
        "terrain) and the full-volume slices (0.0211: 97% on unshadowed pixels, their own "
        "in-scattering through the whole view volume) are within their looser bounds");
  // The froxel grid's bounds (StabilityBounds::froxel, its default depth 32):
  // measured by `shafts stability` at 64x36 on lavapipe, 2026-12-17, times
  // 1.5 rounded up. At 64x36 the grid is 9 x 6 nodes across the screen (one
  // per 8 pixels, passes/froxel.h), each 7 deg of the view, and a pixel's
  // nodes go under the terrain before its own ray ends, where every point
  // reads shadowed: in the valley cases it takes out MORE than the shafts
  // (sun 9 deg: 0.211 against an effect of 0.136; sun 90 deg, nothing
  // shadowed: 0.032), so these bounds record what it does here rather than
  // vouch for it (passes/froxel.cpp: the leak, and why it is not removed);
  // at 640x480 its error is the bench's. Output 1x1: the single pixel is
  // wrong (relative RMSE 1). The 4096x4096 case is not measured: the 64x36
  // bound of the same frame (sun 9.0 deg).
  const std::pair<const char*, double> froxel_bounds[] = {
      {"sun altitude -5.0 deg", 1e-06},                                        // measured 0
      {"sun altitude -0.5 deg", 0.13},                                         // measured 0.0827
      {"sun altitude 0.0 deg", 0.19},                                          // measured 0.125
      {"sun altitude 0.5 deg", 0.22},                                          // measured 0.145
      {"sun altitude 2.0 deg", 0.18},                                          // measured 0.12
      {"sun altitude 9.0 deg", 0.32},                                          // measured 0.211
      {"sun altitude 45.0 deg", 0.085},                                        // measured 0.0561
      {"sun altitude 90.0 deg", 0.048},                                        // measured 0.032
      {"sun exactly behind the camera", 0.073},                                // measured 0.0482
      {"sun exactly in front of the camera", 0.22},                            // measured 0.146
      {"camera at 1 m", 0.32},                                                 // measured 0.21
      {"camera at 8 km", 0.023},                                               // measured 0.0147
      {"camera at 60 km (top of the atmosphere)", 1e-06},                      // measured 0
      {"camera at 200 km looking at the terrain and the limb", 0.031},         // measured 0.0206
      {"camera inside a cloud", 0.00082},                                      // measured 0.000136
      {"cloud density x0", 0.28},                                              // measured 0.182
      {"cloud density x1e-6", 0.28},                                           // measured 0.182
      {"cloud density x1e4", 0.33},                                            // measured 0.218
      {"heavy haze (Mie x50)", 0.033},                                         // measured 0.022
      {"nearly clear air (x1e-3)", 0.0047},                                    // measured 0.00307
      {"Mie g = 0.000", 0.098},                                                // measured 0.0649
      {"Mie g = 0.760", 0.3},                                                  // measured 0.197
      {"Mie g = 0.990", 0.012},                                                // measured 0.00748
      {"Mie g = 0.999", 0.00031},                                              // measured 0.000203
      {"sun irradiance 1e6 (fp16 overflow unless pre-exposed)", 0.32},         // measured 0.211
      {"slices 1", 0.32},                                                      // measured 0.211
      {"slices 2", 0.32},                                                      // measured 0.211
      {"slices 1024", 0.32},                                                   // measured 0.211
      {"shielded volume of zero size (looking up above the terrain)", 1e-06},  // measured 0
      {"terrain entirely in shadow (sun below the horizon)", 1e-06},           // measured 0
      {"scene 100 km from the origin (planet-scale coordinates)", 0.27},       // measured 0.177
      {"flat earth, homogeneous atmosphere (R = H = 1e9 m)", 0.0023},          // measured 0.00153
      {"output 1x1", 1.5},                                                     // measured 1
      {"output 4096x4096", 0.32},
  };
  set_bounds(c, froxel_bounds, &StabilityBounds::froxel);
  // Epipolar sampling's bounds (StabilityBounds::epipolar, its default 128
  // samples along each of 512 lines): measured by `shafts stability` at 64x36
  // on lavapipe, 2026-12-17, times 1.5 rounded up. Its marches are the
  // froxels' integrand at 64 steps and its per-pixel read is depth-aware, so
  // it has no leak under the terrain (valley, sun 9 deg: 0.00666 against the
  // froxels' 0.211); what is left is the interpolation between marched
  // samples. Output 1x1: every line is the one pixel, which is marched.
  // 4096x4096: measured by `shafts stability --all --case 4096`, 2026-12-24,
  // with the wider search of glsl/epipolar_apply.comp for a pixel none of its
  // four samples matches (max error 0.0293), times 1.5 rounded up.
  const std::pair<const char*, double> epipolar_bounds[] = {
      {"sun altitude -5.0 deg", 1e-06},                                 // measured 0
      {"sun altitude -0.5 deg", 0.0033},                                // measured 0.00219
      {"sun altitude 0.0 deg", 0.006},                                  // measured 0.00399
      {"sun altitude 0.5 deg", 0.0074},                                 // measured 0.00492
      {"sun altitude 2.0 deg", 0.0094},                                 // measured 0.00623
      {"sun altitude 9.0 deg", 0.01},                                   // measured 0.00666
      {"sun altitude 45.0 deg", 0.0046},                                // measured 0.00306
      {"sun altitude 90.0 deg", 0.0035},                                // measured 0.00228
      {"sun exactly behind the camera", 0.0021},                        // measured 0.00138
      {"sun exactly in front of the camera", 0.017},                    // measured 0.0112
      {"camera at 1 m", 0.011},                                         // measured 0.00679
      {"camera at 8 km", 0.003},                                        // measured 0.00195
      {"camera at 60 km (top of the atmosphere)", 1e-06},               // measured 0
      {"camera at 200 km looking at the terrain and the limb", 0.002},  // measured 0.00127
      {"camera inside a cloud", 0.00011},                               // measured 6.35e-05
      {"cloud density x0", 0.013},     // measured 0.00983 (0.00807 before the smooth cumulus field)
      {"cloud density x1e-6", 0.013},  // measured 0.00804
      {"cloud density x1e4", 0.031},   // measured 0.0201
      {"heavy haze (Mie x50)", 0.0029},                                        // measured 0.00193
      {"nearly clear air (x1e-3)", 0.00078},                                   // measured 0.000514
      {"Mie g = 0.000", 0.0044},                                               // measured 0.00288
      {"Mie g = 0.760", 0.0096},                                               // measured 0.00637
      {"Mie g = 0.990", 0.00054},                                              // measured 0.000354
      {"Mie g = 0.999", 1.6e-05},                                              // measured 1.06e-05
      {"sun irradiance 1e6 (fp16 overflow unless pre-exposed)", 0.01},         // measured 0.00666
      {"slices 1", 0.01},                                                      // measured 0.00666
      {"slices 2", 0.01},                                                      // measured 0.00666
      {"slices 1024", 0.01},                                                   // measured 0.00666
      {"shielded volume of zero size (looking up above the terrain)", 1e-06},  // measured 0
      {"terrain entirely in shadow (sun below the horizon)", 1e-06},           // measured 0
      {"scene 100 km from the origin (planet-scale coordinates)", 0.0083},     // measured 0.00553
      {"flat earth, homogeneous atmosphere (R = H = 1e9 m)", 0.00016},         // measured 0.000102
      {"output 1x1", 0.013},                                                   // measured 0.00835
      {"output 4096x4096", 0.0045},                                            // measured 0.00299
  };
  set_bounds(c, epipolar_bounds, &StabilityBounds::epipolar);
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
  if (c.check) {
    if (std::string problem = c.check(base); !problem.empty()) {
      StabilityResult res;
      res.case_name = c.name;
      res.method = "(case)";
      res.case_problem = problem;
      out.push_back(res);
      return out;
    }
  }
  if (std::string problem = frame_spec_problem(base); !problem.empty()) {
    StabilityResult res;
    res.case_name = c.name;
    res.method = "(refused)";
    res.error = problem;
    out.push_back(res);
    return out;
  }
  base.sun_disc = false;  // the errors are the sky's and the shafts' (FrameSpec::sun_disc)
  FrameSpec ref = base;
  ref.shaft_method = ShaftMethod::RayMarch;
  ref.shaft_reference_steps = 512;
  int before = validation_message_count();
  ImageRGBA32F reference = r.render(ref).hdr;
  int ref_messages = validation_message_count() - before;
  // Relative RMSE of `img` against `to` (RGB of linear radiance).
  auto rel_rmse = [](const ImageRGBA32F& img, const ImageRGBA32F& to) {
    double se = 0, sr = 0;
    for (size_t i = 0; i < img.rgba.size(); ++i) {
      if (i % 4 == 3) continue;
      double d = double(img.rgba[i]) - to.rgba[i];
      se += d * d;
      sr += double(to.rgba[i]) * to.rgba[i];
    }
    return sr > 0 ? std::sqrt(se / sr) : std::sqrt(se);
  };
  // The same frame without the shafts pass.
  FrameSpec none = base;
  none.shaft_method = ShaftMethod::None;
  before = validation_message_count();
  ImageRGBA32F unshadowed = r.render(none).hdr;
  ref_messages += validation_message_count() - before;  // charged to subtract, as the reference's
  const double reference_vs_unshadowed = rel_rmse(reference, unshadowed);
  double max_ref = 0;  // the reference's largest value, the scale of the max error
  for (size_t i = 0; i < reference.rgba.size(); ++i)
    if (i % 4 != 3) max_ref = std::max(max_ref, double(reference.rgba[i]));
  for (ShaftMethod m : {ShaftMethod::Subtract, ShaftMethod::Subtract32, ShaftMethod::FullVolume,
                        ShaftMethod::RayMarch, ShaftMethod::Froxel, ShaftMethod::Epipolar}) {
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
    res.shafts = img.shafts;
    res.coverage = img.shaft_coverage;
    res.slices = img.shaft_slices;
    double max_diff = 0;
    for (size_t i = 0; i < img.hdr.rgba.size(); ++i) {
      if (i % 4 == 3) continue;
      float v = img.hdr.rgba[i];
      if (!std::isfinite(v)) res.finite = false;
      if (v < 0) res.non_negative = false;
      max_diff = std::max(max_diff, std::abs(double(v) - reference.rgba[i]));
    }
    res.rel_rmse = !res.finite ? INFINITY : rel_rmse(img.hdr, reference);
    res.max_rel_error = !res.finite ? INFINITY : max_ref > 0 ? max_diff / max_ref : max_diff;
    res.rel_diff_unshadowed = !res.finite ? INFINITY : rel_rmse(img.hdr, unshadowed);
    res.reference_vs_unshadowed = reference_vs_unshadowed;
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
  std::string only;
  c.options.push_back({"--case", "", "TEXT",
                       "only the cases whose name contains TEXT (a slow one still needs --all)",
                       "every case", [&](const std::string& v) { only = v; }});
  c.see_also = "engine/app/README.md";
  if (!cli::parse(c, args)) return 0;
  const std::vector<StabilityCase> cases = stability_cases();
  if (!only.empty() && std::none_of(cases.begin(), cases.end(), [&](const StabilityCase& k) {
        return k.name.find(only) != std::string::npos;
      }))
    throw cli::UsageError("--case: no case's name contains '" + only + "'");
  DeviceOptions d;
  d.validate = true;
  Renderer r(d);
  std::ostringstream md;
  {
    VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
    VkPhysicalDeviceProperties2 p{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
    vkGetPhysicalDeviceProperties2(r.device().physical, &p);
    std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
    md << "# Stability suite\n\n"
       << "- date: " << date << "\n"
       << "- device: " << p.properties.deviceName << ", " << driver.driverName << " "
       << driver.driverInfo << "\n"
       << "- host: " << host_description(host_info()) << "\n"
       << "- commit: " << SHAFTS_GIT_COMMIT << "\n"
       << "- cases: " << (all ? "all" : "all but the slow ones (--all adds them)")
       << (only.empty() ? "" : ", only those named with \"" + only + "\"") << "\n\n";
  }
  md << "Every case of `engine/app/stability.cpp` rendered by every shafts method at 64x36 (unless "
        "the case sets the size; validation and synchronization validation on), checked for "
        "finite and non-negative radiance and compared with the ray-marched reference of the "
        "same case (512 steps): relative RMSE of linear radiance over the image, against the "
        "bound the case states for the method's family; max error: the largest |method - "
        "reference| of any pixel and channel over the reference's largest value. Coverage and "
        "slices: the slices' share "
        "of the view volume and the slices drawn (0 for raymarch, froxel and epipolar). `vs no "
        "shafts`: "
        "relative "
        "RMSE against the same frame without the shafts pass; on the reference's row it is the "
        "shafts' whole effect on the image (an error near it: the method does little better "
        "than no shafts; 0: nothing is shadowed in view). `ok` without a known defect fails "
        "`shafts stability`; known defects "
        "(the case's known_over_bound) are marked `known`. Wall ms: one frame, host clock, "
        "validation on, on a shared machine. Regenerate: "
        "`./build/shafts stability --all --out bench/results/stability.md` (from the "
        "repository root).\n\n"
     << "| case | method | finite | ≥ 0 | validation | rel. RMSE vs reference | max error | bound "
        "| coverage | slices | vs no shafts | wall ms | ok |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  int failures = 0;
  std::vector<std::string> known_notes;
  for (const StabilityCase& sc : cases) {
    if (sc.slow && !all) continue;
    if (!only.empty() && sc.name.find(only) == std::string::npos) continue;
    const std::vector<StabilityResult> results = run_stability_case(r, sc, scenes_dir);
    if (!results.empty() && !std::isnan(results[0].reference_vs_unshadowed))
      md << "| " << sc.name << " | (reference, 512 steps) | | | | | | | | | "
         << std::setprecision(3) << results[0].reference_vs_unshadowed << " | | |\n";
    for (const StabilityResult& res : results) {
      if (!res.case_problem.empty()) {
        md << "| " << sc.name
           << " | (case) | | | | the case is not what it says: " << res.case_problem
           << " | | | | | | | **NO** |\n";
        ++failures;
        continue;
      }
      if (!res.error.empty()) {
        md << "| " << sc.name << " | refused | | | | " << res.error << " | | | | | | | yes |\n";
        continue;
      }
      bool known = std::find(sc.known_over_bound.begin(), sc.known_over_bound.end(), res.method) !=
                   sc.known_over_bound.end();
      const double bound = sc.bounds.of(res.method);
      bool ok = res.ok(bound);
      failures += !ok && !known;
      md << "| " << sc.name << " | " << res.method << " | " << (res.finite ? "yes" : "NO") << " | "
         << (res.non_negative ? "yes" : "NO") << " | " << res.validation_messages << " | "
         << std::setprecision(3) << res.rel_rmse << " | " << res.max_rel_error << " | " << bound
         << " | " << std::setprecision(3) << res.coverage << " | " << res.slices << " | ";
      md << std::setprecision(3) << res.rel_diff_unshadowed << " | " << std::fixed
         << std::setprecision(0) << res.wall_ms << std::defaultfloat << " | "
         << (ok      ? "yes"
             : known ? "known"
                     : "**NO**")
         << " |\n";
    }
    if (!sc.known_over_bound.empty()) known_notes.push_back(sc.name + ": " + sc.known_reason);
    std::cerr << "stability: " << sc.name << "\n";
  }
  if (!known_notes.empty()) {
    md << "\nKnown defects (over the bound, listed in the case):\n\n";
    for (const std::string& n : known_notes) md << "- " << n << "\n";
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
