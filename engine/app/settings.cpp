#include "engine/app/settings.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/app/source_tree.h"
#include "engine/frame/frame_settings.h"
#include "engine/scene/scene.h"

namespace shafts {
namespace {

using nlohmann::json;
using Values = std::vector<std::string>;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string num_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string vec3_text(const glm::dvec3& v) {
  return num_text(v.x) + "," + num_text(v.y) + "," + num_text(v.z);
}

double number(const std::string& text) { return std::strtod(text.c_str(), nullptr); }

glm::dvec3 vec3(const std::string& text) {
  glm::dvec3 out;
  const char* p = text.c_str();
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    out[i] = std::strtod(p, &end);
    p = end + 1;
  }
  return out;
}

const char* on_off(bool on) { return on ? "on" : "off"; }

// "X,Y,Z" (what the final view prints).
glm::dvec3 parse_vec3(const std::string& option, const std::string& v) {
  glm::dvec3 out;
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    size_t end = i < 2 ? v.find(',', start) : v.size();
    if (end == std::string::npos || (i == 2 && v.find(',', start) != std::string::npos))
      throw cli::UsageError(option + ": expected X,Y,Z, got '" + v + "'");
    out[i] = cli::parse_double(option, v.substr(start, end - start), -1e12, 1e12);
    start = end + 1;
  }
  return out;
}

// Unit length unless already (so printed unit vectors come back bit for bit).
glm::dvec3 unit_or_throw(const std::string& option, glm::dvec3 v) {
  double len = glm::length(v);
  if (!(len > 0)) throw cli::UsageError(option + ": the vector is zero");
  return std::abs(len - 1.0) < 1e-12 ? v : v / len;
}

// The camera's up made orthogonal to its view direction, once both are set.
void orthogonalize_up(Camera& c) {
  glm::dvec3 u = c.up, fw = c.forward;
  if (std::abs(glm::dot(u, fw)) > 1e-12) {
    u -= glm::dot(u, fw) * fw;
    if (glm::length(u) < 1e-6) throw cli::UsageError("--camera-up: parallel to the view");
    c.up = glm::normalize(u);
  }
}

// The degrees that make an angle exactly, when some do: the frame's angle
// `radians` was made from degrees (typed, or a slider's) that its quotient
// by kDeg gives back only to a few ulps. `exact(d)` tests a candidate; tried
// first the quotient rounded to 12 digits (what was typed, usually; `wrap`:
// also a turn either way, for an azimuth typed outside (-180, 180]), then the
// quotient and its neighbours, nearest first.
template <class Exact>
std::optional<double> exact_degrees(double radians, bool wrap, Exact exact) {
  const double d = radians / kDeg;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", d);
  const double rounded = std::strtod(buf, nullptr);
  for (double turn : wrap ? std::vector<double>{0, 360, -360} : std::vector<double>{0})
    if (exact(rounded + turn)) return rounded + turn;
  double up = d, down = d;
  if (exact(d)) return d;
  for (int i = 0; i < 64; ++i) {
    up = std::nextafter(up, 1e300);
    down = std::nextafter(down, -1e300);
    if (exact(up)) return up;
    if (exact(down)) return down;
  }
  return std::nullopt;
}

std::string fov_text(const FrameSpec& s) {
  auto exact = [&](double d) { return d * kDeg == s.camera.yfov; };
  return num_text(exact_degrees(s.camera.yfov, false, exact).value_or(s.camera.yfov / kDeg));
}

// The sun's altitude and azimuth in degrees that give back its direction
// exactly (the final view must render the same frame), when some do (a
// scene's direction may not be made of angles).
std::pair<double, double> sun_degrees(const FrameSpec& s) {
  const SunAngles a = sun_angles(s.sun_direction);
  std::optional<double> azimuth;
  auto altitude_exact = [&](double alt) {
    azimuth = exact_degrees(a.azimuth, true, [&](double az) {
      return sun_direction(alt * kDeg, az * kDeg) == s.sun_direction;
    });
    return azimuth.has_value();
  };
  if (std::optional<double> alt = exact_degrees(a.altitude, false, altitude_exact))
    return {*alt, *azimuth};
  return {a.altitude / kDeg, a.azimuth / kDeg};
}

// Accessors of the settings that are one field of the frame.
SettingAccess field(uint32_t FrameSpec::*f) {
  return {[f](const FrameSpec& s) { return Values{std::to_string(s.*f)}; },
          [f](FrameSpec& s, const Values& v, const SettingValues&) {
            s.*f = uint32_t(number(v.back()));
          }};
}
SettingAccess field(double FrameSpec::*f) {
  return {[f](const FrameSpec& s) { return Values{num_text(s.*f)}; },
          [f](FrameSpec& s, const Values& v, const SettingValues&) { s.*f = number(v.back()); }};
}
SettingAccess field(bool FrameSpec::*f) {
  return {[f](const FrameSpec& s) { return Values{on_off(s.*f)}; },
          [f](FrameSpec& s, const Values& v, const SettingValues&) { s.*f = v.back() == "on"; }};
}
// An enum field spelled by its name functions (shaft_method_name, ...).
template <class E>
SettingAccess field(E FrameSpec::*f, const char* (*name)(E),
                    std::optional<E> (*parse)(std::string_view)) {
  return {
      [f, name](const FrameSpec& s) { return Values{name(s.*f)}; },
      [f, parse](FrameSpec& s, const Values& v, const SettingValues&) { s.*f = *parse(v.back()); }};
}
// One of the pass toggles, which make_frame_spec applies to the scene.
SettingAccess scene_part(bool (FrameSpec::*has)() const) {
  return {[has](const FrameSpec& s) { return Values{on_off((s.*has)())}; }};
}

// A swept value's label word: `prefix` and the value, none for `unlabelled`
// (the bench's default).
std::function<std::string(const std::string&)> label_word(std::string prefix,
                                                          std::string unlabelled = "") {
  return [prefix, unlabelled](const std::string& v) {
    return v == unlabelled ? std::string() : prefix + v;
  };
}

std::string methods_text() {
  std::string methods;
  for (const std::string& m : shaft_method_names()) methods += (methods.empty() ? "" : "|") + m;
  return methods;
}

// The image and the camera. The altitude sets the position's y (after
// --camera-position, if both); the camera's vectors are made unit and
// orthogonal once both are set.
void add_camera_settings(std::vector<Setting>& t) {
  t.push_back({
      .name = "width",
      .option = "--width",
      .value_name = "W",
      .help = "output width in pixels",
      .default_text = "640 or the scene's",
      .type = SettingType::Int,
      .min = 1,
      .max = double(kMaxRenderExtent),
      .scene = true,
      .batch = {.key = "width", .order = 210},
      .record = "/width",
      .access = field(&FrameSpec::width),
  });
  t.push_back({
      .name = "height",
      .option = "--height",
      .value_name = "H",
      .help = "output height in pixels",
      .default_text = "480 or the scene's",
      .type = SettingType::Int,
      .min = 1,
      .max = double(kMaxRenderExtent),
      .scene = true,
      .batch = {.key = "height", .order = 220},
      .record = "/height",
      .access = field(&FrameSpec::height),
  });
  t.push_back({
      .name = "projection",
      .option = "--projection",
      .value_name = "P",
      .help = "perspective|fisheye (upward hemisphere, equidistant)",
      .default_text = "perspective",
      .type = SettingType::Choice,
      .choices = {"perspective", "fisheye"},
      .batch = {.key = "projection", .order = 190},
      .record = "/projection",
      .access = {[](const FrameSpec& s) {
                   return Values{s.projection == Projection::Fisheye ? "fisheye" : "perspective"};
                 },
                 [](FrameSpec& s, const Values& v, const SettingValues&) {
                   s.projection =
                       v.back() == "fisheye" ? Projection::Fisheye : Projection::Perspective;
                 }},
  });
  t.push_back({
      .name = "fov",
      .option = "--fov",
      .value_name = "DEG",
      .help = "vertical field of view of the perspective camera",
      .default_text = "60 or the scene's",
      .type = SettingType::Number,
      .min = 1,
      .max = 179,
      .scene = true,
      .batch = {.key = "fov", .order = 160, .name_part = "fov"},
      .record = "/camera/fov_deg",
      .access = {[](const FrameSpec& s) { return Values{fov_text(s)}; },
                 [](FrameSpec& s, const Values& v, const SettingValues&) {
                   s.camera.yfov = number(v.back()) * kDeg;
                 },
                 [](const FrameSpec& s) { return json(s.camera.yfov / kDeg); }},
  });
  t.push_back({
      .name = "camera_altitude",
      .option = "--camera-altitude",
      .value_name = "M",
      .help = "camera height above the ground in metres",
      .default_text = "1.7 or the scene's",
      .type = SettingType::Number,
      .min = 0,
      .max = 1e7,
      .scene = true,
      .batch = {.key = "camera_altitude", .order = 170, .name_part = "cam"},
      .covered_by = "camera_position",
      .access = {[](const FrameSpec&) { return Values{}; },
                 [](FrameSpec& s, const Values& v, const SettingValues&) {
                   s.camera.position.y = number(v.back());
                 }},
  });
  t.push_back({
      .name = "camera_position",
      .option = "--camera-position",
      .value_name = "X,Y,Z",
      .help = "camera position in metres",
      .default_text = "the scene's",
      .type = SettingType::Vec3,
      .scene = true,
      .record = "/camera/position",
      .access = {[](const FrameSpec& s) { return Values{vec3_text(s.camera.position)}; },
                 [](FrameSpec& s, const Values& v, const SettingValues& all) {
                   s.camera.position = vec3(v.back());
                   if (auto alt = all.find("camera_altitude"); alt != all.end())
                     s.camera.position.y = number(alt->second.back());
                 }},
  });
  t.push_back({
      .name = "camera_forward",
      .option = "--camera-forward",
      .value_name = "X,Y,Z",
      .help = "view direction (normalised)",
      .default_text = "the scene's",
      .type = SettingType::Vec3,
      .scene = true,
      .record = "/camera/forward",
      .access = {[](const FrameSpec& s) { return Values{vec3_text(s.camera.forward)}; },
                 [](FrameSpec& s, const Values& v, const SettingValues& all) {
                   s.camera.forward = unit_or_throw("--camera-forward", vec3(v.back()));
                   if (!all.count("camera_up")) orthogonalize_up(s.camera);  // else with the up
                 }},
  });
  t.push_back({
      .name = "camera_up",
      .option = "--camera-up",
      .value_name = "X,Y,Z",
      .help = "camera up (made orthogonal to the view direction)",
      .default_text = "the scene's",
      .type = SettingType::Vec3,
      .scene = true,
      .record = "/camera/up",
      .access = {[](const FrameSpec& s) { return Values{vec3_text(s.camera.up)}; },
                 [](FrameSpec& s, const Values& v, const SettingValues&) {
                   s.camera.up = unit_or_throw("--camera-up", vec3(v.back()));
                   orthogonalize_up(s.camera);
                 }},
  });
}

// The sun: both angles given make the direction together (one
// sun_direction); one given keeps the other's.
void add_sun_settings(std::vector<Setting>& t) {
  t.push_back({
      .name = "sun_altitude",
      .option = "--sun-altitude",
      .value_name = "DEG",
      .help = "sun altitude above the horizon",
      .default_text = "30 or the scene's",
      .type = SettingType::Number,
      .min = -90,
      .max = 90,
      .scene = true,
      .batch = {.key = "sun_altitude", .order = 40, .name_part = "alt"},
      .record = "/sun/altitude_deg",
      .access = {
          [](const FrameSpec& s) { return Values{num_text(sun_degrees(s).first)}; },
          [](FrameSpec& s, const Values& v, const SettingValues& all) {
            auto az = all.find("sun_azimuth");
            s.sun_direction = sun_direction(number(v.back()) * kDeg,
                                            az != all.end() ? number(az->second.back()) * kDeg
                                                            : sun_angles(s.sun_direction).azimuth);
          },
          [](const FrameSpec& s) { return json(sun_angles(s.sun_direction).altitude / kDeg); }},
  });
  t.push_back({
      .name = "sun_azimuth",
      .option = "--sun-azimuth",
      .value_name = "DEG",
      .help = "sun azimuth from -Z toward +X",
      .default_text = "0 or the scene's",
      .type = SettingType::Number,
      .min = -360,
      .max = 360,
      .scene = true,
      .batch = {.key = "sun_azimuth", .order = 50, .name_part = "az"},
      .record = "/sun/azimuth_deg",
      .access = {
          [](const FrameSpec& s) { return Values{num_text(sun_degrees(s).second)}; },
          [](FrameSpec& s, const Values& v, const SettingValues& all) {
            if (all.count("sun_altitude")) return;  // set with the altitude
            s.sun_direction =
                sun_direction(sun_angles(s.sun_direction).altitude, number(v.back()) * kDeg);
          },
          [](const FrameSpec& s) { return json(sun_angles(s.sun_direction).azimuth / kDeg); }},
  });
  t.push_back({
      .name = "sun_disc",
      .option = "--sun-disc",
      .value_name = "on|off",
      .help = "the sun's disc in the sky (off: the sky without it, as the bench and the "
              "stability table render it)",
      .default_text = "on",
      .type = SettingType::OnOff,
      .batch = {.key = "sun_disc", .order = 55, .name_part = "disc"},
      .record = "/sun_disc",
      .access = field(&FrameSpec::sun_disc),
  });
  t.push_back({
      .name = "exposure",
      .option = "--exposure",
      .value_name = "E",
      .help = "exposure applied before the PNG tonemap",
      .default_text = "8",
      .type = SettingType::Number,
      .min = 0,
      .max = 1e9,
      .batch = {.key = "exposure", .order = 180, .name_part = "exp"},
      .record = "/exposure",
      .access = field(&FrameSpec::exposure),
  });
}

// The shafts (passes/shafts.h).
void add_shaft_settings(std::vector<Setting>& t) {
  t.push_back({
      .name = "shaft_method",
      .option = "--method",
      .value_name = "M",
      .help = "shafts of light: " + methods_text(),
      .default_text = "subtract or the scene's",
      .type = SettingType::Choice,
      .choices = shaft_method_names(),
      .scene = true,
      .batch = {.key = "method", .order = 10},
      .record = "/shaft_method",
      .access = field(&FrameSpec::shaft_method, shaft_method_name, parse_shaft_method),
  });
  t.push_back({
      .name = "shaft_slices",
      .option = "--slices",
      .value_name = "N",
      .help = "sampling slices of the shafts (paper Fig. 7)",
      .default_text = "83 or the scene's",
      .type = SettingType::Int,
      .min = kMinSlices,
      .max = kMaxSliceSetting,
      .scene = true,
      .batch = {.key = "slices", .order = 60, .name_part = "n"},
      .record = "/shaft_slices",
      // Labelled by the bench as its configurations' n.
      .sweep = {"--slices", "N,N,...", "shaft slice counts", "8,16,32,54,83,128,256"},
      .access = field(&FrameSpec::shaft_slices),
  });
  t.push_back({
      .name = "shaft_density",
      .option = "--shaft-density",
      .value_name = "constant|local",
      .help =
          "I_v of eq. 7 for the slice methods: the real density at each sample with g_view "
          "along the ray, from the camera's scattering volume (beyond the paper: removes the "
          "constant density's bias, measured in passes/README.md), or the paper's constant density",
      .default_text = "local",
      .type = SettingType::Choice,
      .choices = shaft_density_names(),
      .batch = {.key = "shaft_density", .order = 20},
      .record = "/shaft_density",
      .access = field(&FrameSpec::shaft_density, shaft_density_name, parse_shaft_density),
  });
  t.push_back({
      .name = "shaft_scale",
      .option = "--shaft-scale",
      .value_name = "S",
      .help = "render the shafts' slices at S times the output's width and height (0.5: a "
              "quarter of the fragments) and upsample them with depth awareness; methods "
              "subtract and subtract32 only",
      .default_text = "1",
      .type = SettingType::Number,
      .min = kMinShaftScale,
      .max = 1,
      .batch = {.key = "shaft_scale", .order = 70, .name_part = "ss"},
      .record = "/shaft_scale",
      .sweep = {"--shaft-scale", "S,S,...",
                "the subtract methods' slices at each of these fractions of the frame's "
                "width and height, depth-aware upsampled (as `render --shaft-scale`; "
                "the other methods stay at full resolution)",
                "1",
                [](const std::string& v) {
                  std::ostringstream o;  // 6 digits, as the bench always labelled it
                  o << number(v);
                  return number(v) == 1 ? std::string() : "scale=" + o.str();
                }},
      .access = field(&FrameSpec::shaft_scale),
  });
  t.push_back({
      .name = "slice_offsets",
      .option = "--slice-offsets",
      .value_name = "interleaved|midpoint",
      .help = "where methods subtract and subtract32 sample each slice's slab: each pixel at its "
              "own offset from a fixed 4 x 4 pattern, then a depth-aware blur of the shafts (no "
              "slice bands), or every pixel at the slab's middle (the paper's)",
      .default_text = "interleaved",
      .type = SettingType::Choice,
      .choices = slice_offsets_names(),
      .batch = {.key = "slice_offsets", .order = 30},
      .record = "/slice_offsets",
      .sweep = {"--slice-offsets", "midpoint|interleaved|midpoint,interleaved",
                "where subtract and subtract32 sample each slab: its middle (the paper's), or "
                "interleaved per-pixel offsets with the shafts' depth-aware blur (as `render "
                "--slice-offsets`); both: each such configuration twice, interleaved in time",
                "midpoint", label_word("", "midpoint")},
      .access = field(&FrameSpec::slice_offsets, slice_offsets_name, parse_slice_offsets),
  });
  t.push_back({
      .name = "froxel_depth",
      .option = "--froxel-depth",
      .value_name = "N",
      .help = "method froxel: cells of its frustum-aligned grid along each view ray",
      .default_text = std::to_string(FrameSpec{}.froxel_depth),
      .type = SettingType::Int,
      .min = 1,
      .max = double(kMaxFroxelDepth),
      .batch = {.key = "froxel_depth", .order = 80, .name_part = "fd"},
      .record = "/froxel_depth",
      .sweep = {"--froxel-depths", "N,N,...",
                "froxel grid depths, cells along each ray (method froxel)", "16,32,64,128"},
      .access = field(&FrameSpec::froxel_depth),
  });
  t.push_back({
      .name = "epipolar_samples",
      .option = "--epipolar-samples",
      .value_name = "N",
      .help = "method epipolar: samples along each epipolar line (a few ray-marched, "
              "the rest interpolated)",
      .default_text = std::to_string(FrameSpec{}.epipolar_samples),
      .type = SettingType::Int,
      .min = 2,
      .max = double(kMaxEpipolarSamples),
      .batch = {.key = "epipolar_samples", .order = 90, .name_part = "es"},
      .record = "/epipolar_samples",
      .sweep = {"--epipolar-samples", "N,N,...",
                "samples along each epipolar line (method epipolar)", "64,128,256,512"},
      .access = field(&FrameSpec::epipolar_samples),
  });
  t.push_back({
      .name = "epipolar_trees",
      .option = "--epipolar-trees",
      .value_name = "on|off",
      .help = "method epipolar: on, each march tests the shadow map only where 1D min/max trees "
              "of it along the line cannot tell lit from shadowed (the same image); off, at "
              "every step",
      .default_text = "off",
      .type = SettingType::OnOff,
      .batch = {.key = "epipolar_trees", .order = 100, .name_part = "trees"},
      .record = "/epipolar_trees",
      .sweep = {"--epipolar-trees", "off|on|off,on",
                "whether epipolar sampling's marches take the shadow test from 1D min/max trees "
                "(as `render --epipolar-trees`); both: each epipolar configuration twice, "
                "interleaved in time",
                "off", [](const std::string& v) { return v == "on" ? "trees" : ""; }},
      .access = field(&FrameSpec::epipolar_trees),
  });
}

// The clouds (passes/clouds.h) and the terrain.
void add_media_settings(std::vector<Setting>& t) {
  t.push_back({
      .name = "cloud_slices",
      .option = "--cloud-slices",
      .value_name = "N",
      .help = "sampling slices of the clouds (paper §4.2)",
      .default_text = "83 or the scene's",
      .type = SettingType::Int,
      .min = kMinSlices,
      .max = kMaxSliceSetting,
      .scene = true,
      .batch = {.key = "cloud_slices", .order = 110, .name_part = "cs"},
      .record = "/cloud_slices",
      .sweep = {"--cloud-slices", "N,N,...",
                "cloud slice counts: every configuration of a scene with clouds at each (adds "
                "the \"Cloud passes\" table)",
                "each scene's own (83 in cumulus)", label_word("clouds=")},
      .access = field(&FrameSpec::cloud_slices),
  });
  t.push_back({
      .name = "cloud_ambient",
      .option = "--cloud-ambient",
      .value_name = "A",
      .help = "the clouds' ambient term (paper §7), a fraction of the sunlight",
      .default_text = "1 or the scene's",
      .type = SettingType::Number,
      .min = 0,
      .max = kMaxCloudAmbient,
      .scene = true,
      .batch = {.key = "cloud_ambient", .order = 120, .name_part = "amb"},
      .record = "/cloud_ambient",
      .access = field(&FrameSpec::cloud_ambient),
  });
  t.push_back({
      .name = "terrain_ambient",
      .option = "--terrain-ambient",
      .value_name = "A",
      .help = "the terrain's skylight, a fraction of the sun's irradiance",
      .default_text = "0.12 or the scene's",
      .type = SettingType::Number,
      .min = 0,
      .max = kMaxTerrainAmbient,
      .scene = true,
      .batch = {.key = "terrain_ambient", .order = 130, .name_part = "tamb"},
      .record = "/terrain_ambient",
      .access = field(&FrameSpec::terrain_ambient),
  });
  // A batch renders its items on one renderer, which makes the map anew
  // when the size changes.
  t.push_back({
      .name = "shadow_map_size",
      .option = "--shadow-map-size",
      .value_name = "N",
      .help = "the terrain's shadow map is N x N texels over the whole terrain",
      .default_text = "2048",
      .type = SettingType::Int,
      .min = 16,
      .max = 16384,
      .batch = {.key = "shadow_map_size", .order = 140, .name_part = "sm"},
      .record = "/shadow_map_size",
      .sweep = {"--shadow-map-size", "N,N,...",
                "shadow-map sizes: every configuration of a scene with terrain at each "
                "(the terrain passes' cost against shadow-map size)",
                "2048", label_word("shadow=")},
      .access = field(&FrameSpec::shadow_map_size),
  });
  // The viewer's pass toggles start from these.
  t.push_back({
      .name = "terrain",
      .option = "--no-terrain",
      .help = "leave the scene's terrain (and its shadows) out",
      .type = SettingType::Switch,
      .record = "/terrain",
      .access = scene_part(&FrameSpec::has_terrain),
  });
  t.push_back({
      .name = "clouds",
      .option = "--no-clouds",
      .help = "leave the scene's cloud volume out",
      .type = SettingType::Switch,
      .record = "/clouds",
      .access = scene_part(&FrameSpec::has_clouds),
  });
  t.push_back({
      .name = "surface_shadows",
      .option = "--no-surface-shadows",
      .help = "light the terrain as if nothing shadowed it (shafts are kept)",
      .type = SettingType::Switch,
      .record = "/surface_shadows",
      .access = field(&FrameSpec::surface_shadows),
  });
  t.push_back({
      .name = "shaft_cull",
      .option = "--no-shaft-culling",
      .help = "shade every fragment of the subtract methods' slices, lit ones too, instead of "
              "only where shadow may be (the same image; for measuring what the cull mask "
              "saves)",
      .type = SettingType::Switch,
      .record = "/shaft_cull",
      .sweep = {"--shaft-culling", "on|off|on,off",
                "the subtract methods' slices shaded only where shadow may be (on), or "
                "every fragment (off, `render --no-shaft-culling`); both: each "
                "configuration twice, interleaved, to measure what the mask saves",
                "on", [](const std::string& v) { return v == "off" ? "unculled" : ""; }},
      .access = field(&FrameSpec::shaft_cull),
  });
}

// Render graph experiments (engine/graph/graph.h).
void add_graph_settings(std::vector<Setting>& t) {
  t.push_back({
      .name = "image_formats",
      .option = "--image-format",
      .value_name = "NAME=FORMAT",
      .help = "make the render graph's image NAME (as `shafts graph` lists them) in FORMAT, e.g. "
              "shafts_shielded=R32G32B32A32_SFLOAT; repeatable; refused when a pass cannot use it",
      .type = SettingType::ImageFormat,
      .batch = {.key = "image_format", .order = 230, .name_part = "fmt"},
      .record = "/image_formats",
      .access = {[](const FrameSpec& s) {
                   Values out;
                   for (const auto& [image, format] : s.image_formats)
                     out.push_back(image + "=" + format);
                   return out;
                 },
                 [](FrameSpec& s, const Values& v, const SettingValues&) {
                   s.image_formats.clear();
                   for (const std::string& item : v) {
                     size_t eq = item.find('=');
                     s.image_formats.emplace_back(item.substr(0, eq), item.substr(eq + 1));
                   }
                 },
                 [](const FrameSpec& s) { return json(s.image_formats); }},
  });
  t.push_back({
      .name = "aliasing",
      .option = "--aliasing",
      .value_name = "on|off",
      .help = "transient images whose lifetimes do not overlap share memory",
      .default_text = "on",
      .type = SettingType::OnOff,
      .record = "/aliasing",
      .access = field(&FrameSpec::aliasing),
  });
}

std::vector<Setting> all_settings() {
  std::vector<Setting> t;
  add_camera_settings(t);
  add_sun_settings(t);
  add_shaft_settings(t);
  add_media_settings(t);
  add_graph_settings(t);
  return t;
}

}  // namespace

const std::vector<Setting>& frame_settings() {
  static const std::vector<Setting> t = all_settings();
  return t;
}

const Setting* find_setting(const std::string& name) {
  for (const Setting& s : frame_settings())
    if (name == s.name) return &s;
  return nullptr;
}

std::string check_setting_value(const Setting& s, const std::string& option,
                                const std::string& text) {
  switch (s.type) {
    case SettingType::Int:
      return std::to_string(cli::parse_int(option, text, int(s.min), int(s.max)));
    case SettingType::Number:
      return num_text(cli::parse_double(option, text, s.min, s.max));
    case SettingType::Choice:
      return cli::parse_choice(option, text, s.choices);
    case SettingType::OnOff:
      return on_off(cli::parse_on_off(option, text));
    case SettingType::Switch:  // the flag itself: off; a sweep's item: on or off
      return text.empty() ? "off" : on_off(cli::parse_on_off(option, text));
    case SettingType::Vec3:
      return vec3_text(parse_vec3(option, text));
    case SettingType::ImageFormat: {
      auto [image, format] = cli::parse_image_format(option, text);
      return image + "=" + format;
    }
  }
  return text;
}

void add_frame_options(cli::Command& c, SettingValues& values, DeviceOptions& device) {
  for (const Setting& s : frame_settings()) {
    c.options.push_back(
        {s.option, "", s.value_name, s.help, s.default_text, [&values, &s](const std::string& v) {
           std::string checked = check_setting_value(s, s.option, v);
           std::vector<std::string>& slot = values[s.name];
           if (s.type != SettingType::ImageFormat) slot.clear();
           slot.push_back(std::move(checked));
         }});
    if (std::string(s.name) == "exposure") add_device_options(c, device);
  }
}

void add_device_options(cli::Command& c, DeviceOptions& device) {
  c.options.push_back({"--device", "", "N|NAME", "Vulkan device: index or part of its name",
                       "a GPU if there is one, else the first",
                       [&](const std::string& v) { device.selector = v; }});
  c.options.push_back({"--validate", "", "",
                       "Khronos validation + synchronization validation; "
                       "any message makes the exit code 3",
                       "off (or env SHAFTS_VALIDATE=1)",
                       [&](const std::string&) { device.validate = true; }});
  std::string names;  // from the table, so a new capability is in the help
  for (const CapabilityInfo& k : capability_table()) names += std::string(k.name) + ", ";
  c.options.push_back(
      {"--device-without", "", "NAME,...",
       "treat these optional device capabilities as absent (not enabled), to run their "
       "fallbacks: " +
           names + "or all",
       "none (or env SHAFTS_DEVICE_WITHOUT=NAME,...)", [&](const std::string& v) {
         try {
           device.without |= parse_capability_mask(v, "--device-without");
         } catch (const std::invalid_argument& e) {
           throw cli::UsageError(e.what());
         }
       }});
}

void apply_settings(FrameSpec& spec, const SettingValues& values) {
  for (const Setting& s : frame_settings()) {
    auto it = values.find(s.name);
    if (it != values.end() && s.access.apply) s.access.apply(spec, it->second, values);
  }
}

SettingValues settings_from_batch(const json& settings) {
  SettingValues out;
  for (const Setting& s : frame_settings()) {
    if (!*s.batch.key || !settings.contains(s.batch.key)) continue;
    const json& v = settings[s.batch.key];
    Values& texts = out[s.name];
    if (s.type == SettingType::Int)
      texts = {std::to_string(v.get<int64_t>())};
    else if (s.type == SettingType::Number)
      texts = {num_text(v.get<double>())};
    else if (s.type == SettingType::ImageFormat)  // "NAME=FORMAT,NAME=FORMAT"
      texts = cli::parse_list(
          s.batch.key, v.get<std::string>(),
          [&](const std::string& item) { return check_setting_value(s, s.batch.key, item); },
          /*allow_repeats=*/true);
    else
      texts = {v.get<std::string>()};
  }
  return out;
}

FrameSpec sky_frame() {
  FrameSpec s;
  s.camera.position = {0.0, 1.7, 0.0};
  s.camera.yfov = 60.0 * kDeg;
  s.sun_direction = sun_direction(30.0 * kDeg, 0.0);
  return s;
}

FrameSpec make_frame_spec(const SettingValues& values, const std::optional<std::string>& scene_file,
                          bool scene_toggles) {
  FrameSpec s = sky_frame();
  if (scene_file) {
    auto scene = std::make_shared<Scene>(load_scene(*scene_file));
    if (scene_toggles && values.count("terrain")) scene->terrain.reset();
    if (scene_toggles && values.count("clouds")) scene->clouds.reset();
    s = spec_from_scene(std::move(scene));
  }
  apply_settings(s, values);
  if (std::string p = shaft_scale_problem(s); !p.empty())
    throw cli::UsageError("--shaft-scale: " + p);
  return s;
}

std::string final_view_args(const FrameSpec& spec, const FrameSpec& scene_frame) {
  std::string out;
  for (const Setting& s : frame_settings()) {
    Values v = s.access.get(spec);
    if (v.empty() || (!s.scene && v == s.access.get(scene_frame))) continue;
    if (s.type == SettingType::Switch && v.front() != "off") continue;
    for (const std::string& text : v) {
      if (!out.empty()) out += " ";
      out += s.option;
      if (s.type != SettingType::Switch) out += " " + text;
    }
  }
  return out;
}

void add_settings_to_record(json& frame, const FrameSpec& spec) {
  for (const Setting& s : frame_settings()) {
    if (!*s.record) continue;
    json v;
    if (s.access.record) {
      v = s.access.record(spec);
    } else {
      const std::string text = s.access.get(spec).at(0);
      switch (s.type) {
        case SettingType::Int:
          v = uint32_t(number(text));
          break;
        case SettingType::Number:
          v = number(text);
          break;
        case SettingType::OnOff:
        case SettingType::Switch:
          v = text == "on";
          break;
        case SettingType::Vec3: {
          glm::dvec3 x = vec3(text);
          v = json::array({x.x, x.y, x.z});
          break;
        }
        default:
          v = text;
      }
    }
    frame[json::json_pointer(s.record)] = v;
  }
}

}  // namespace shafts
