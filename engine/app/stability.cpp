#include "engine/app/stability.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <span>
#include <sstream>
#include <stdexcept>

#include "engine/app/cli.h"
#include "engine/app/source_tree.h"
#include "engine/core/host.h"
#include "engine/frame/renderer.h"
#include "engine/vk/device.h"
#include "git_commit.h"

namespace shafts {
namespace {

using nlohmann::json;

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

// How a case changes its scene's frame: `setup` in the cases' file, with
// `value` where the setup takes one. A setup whose frame must be what the
// case's name claims has a check (StabilityCase::check).
enum class SetupValue { None, Number, Count };  // Count: a positive integer
struct CaseSetup {
  const char* name;
  SetupValue value;
  void (*modify)(FrameSpec&, double value);
  std::string (*check)(const FrameSpec&);  // null: nothing to check
};

const CaseSetup kCaseSetups[] = {
    {"sun altitude", SetupValue::Number,  // degrees, at the scene's azimuth
     [](FrameSpec& s, double v) { sun_at(s, v); }, nullptr},
    // The sun exactly behind and exactly in front of the camera: the
    // half-angle vector of the slices degenerates (passes/shafts.h: n =
    // forward then). The valley camera looks 3 deg up, so behind it the sun
    // would be below the horizon: the camera is pitched 4 deg down and the
    // sun put at -forward, 4 deg up. In front: the scene's camera, the sun at
    // +forward, 3 deg up.
    {"sun behind the camera", SetupValue::None,
     [](FrameSpec& s, double) {
       pitch_camera(s, -4.0);
       s.sun_direction = -s.camera.forward;
     },
     [](const FrameSpec& s) {
       if (!(s.sun_direction.y > 0)) return std::string("the sun is not above the horizon");
       return sun_exactly_along_forward(s, -1.0);
     }},
    {"sun in front of the camera", SetupValue::None,
     [](FrameSpec& s, double) { s.sun_direction = s.camera.forward; },
     [](const FrameSpec& s) {
       if (!(s.sun_direction.y > 0)) return std::string("the sun is not above the horizon");
       return sun_exactly_along_forward(s, 1.0);
     }},
    {"camera above the ground", SetupValue::Number,  // metres above the terrain under it
     [](FrameSpec& s, double v) {
       auto h = s.scene->terrain->heightmap->height_at(s.camera.position.x, s.camera.position.z);
       s.camera.position.y = (h ? *h : 0.0) + v;
     },
     nullptr},
    {"camera height", SetupValue::Number,  // world y, metres
     [](FrameSpec& s, double v) { s.camera.position.y = v; }, nullptr},
    // In space over the valley: 200 km above the ground sphere and 400 km
    // from the terrain (30 km across, around the origin), looking between the
    // terrain and the limb with both in the vertical field of view, so the
    // terrain is in view and every shafts method runs.
    {"camera in space over the terrain", SetupValue::None,
     [](FrameSpec& s, double) {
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
     [](const FrameSpec& s) {
       double a = altitude_of(s.camera.position, s.atmosphere.ground_radius);
       if (std::abs(a - 200000) > 1) return "the camera is at " + std::to_string(a) + " m";
       return std::string();
     }},
    {"camera in the densest cloud voxel", SetupValue::None,
     [](FrameSpec& s, double) {
       const CloudVolume& v = *s.scene->clouds;
       size_t best = 0;
       for (size_t i = 0; i < v.density.size(); ++i)
         if (v.density[i] > v.density[best]) best = i;
       glm::dvec3 unit((best % v.dims.x + 0.5) / v.dims.x,
                       ((best / v.dims.x) % v.dims.y + 0.5) / v.dims.y,
                       (best / (size_t(v.dims.x) * v.dims.y) + 0.5) / v.dims.z);
       s.camera.position = glm::dvec3(v.unit_cube_to_world * glm::dvec4(unit, 1.0));
     },
     nullptr},
    {"cloud density scale", SetupValue::Number,  // optical-depth extremes
     [](FrameSpec& s, double k) {
       auto scene = std::make_shared<Scene>(*s.scene);
       for (float& v : scene->clouds->density) v = float(v * k);
       scene->clouds->density_scale *= k;
       s.scene = scene;
     },
     nullptr},
    {"Mie scale", SetupValue::Number,  // haze: Mie scattering and extinction
     [](FrameSpec& s, double k) {
       s.atmosphere.mie_scattering *= k;
       s.atmosphere.mie_extinction *= k;
     },
     nullptr},
    {"scattering scale", SetupValue::Number,  // all of the air's scattering and extinction
     [](FrameSpec& s, double k) {
       s.atmosphere.rayleigh_scattering *= k;
       s.atmosphere.mie_scattering *= k;
       s.atmosphere.mie_extinction *= k;
     },
     nullptr},
    {"Mie g", SetupValue::Number, [](FrameSpec& s, double g) { s.atmosphere.mie_g = g; }, nullptr},
    {"sun irradiance scale", SetupValue::Number,
     [](FrameSpec& s, double k) { s.atmosphere.sun_irradiance *= k; }, nullptr},
    {"slices", SetupValue::Count, [](FrameSpec& s, double n) { s.shaft_slices = uint32_t(n); },
     nullptr},
    // A shielded volume of zero size with the terrain and the shafts pass
    // present: the camera 100 m above the terrain's highest point, looking up
    // so steeply that the lowest edge of the view is above the horizon. No
    // view ray can then cross a shadow (sunlight comes from above the
    // terrain), the bound of passes/shafts.h (under the highest point) misses
    // the view volume, and the slice methods draw nothing.
    {"looking up above the terrain", SetupValue::None,
     [](FrameSpec& s, double) {
       s.camera.position.y = terrain_top(s) + 100;
       pitch_camera(s, s.camera.yfov / 2 / kDeg + 10);
     },
     [](const FrameSpec& s) {
       if (!(s.camera.position.y > terrain_top(s)))
         return std::string("the camera is not above the terrain");
       // The lowest view direction (bottom edge, no roll) must rise.
       if (!(std::asin(s.camera.forward.y) - s.camera.yfov / 2 > 0))
         return std::string("the view reaches below the horizon");
       return std::string();
     }},
    // Terrain and camera moved `v` metres along x: world positions are large
    // (planet-scale coordinates), and the ground sphere there is below y = 0.
    {"scene offset along x", SetupValue::Number,
     [](FrameSpec& s, double v) {
       auto scene = std::make_shared<Scene>(*s.scene);
       const glm::dvec3 offset(v, 0, 0);
       for (glm::vec3& p : scene->terrain->mesh.positions) p += glm::vec3(offset);
       scene->terrain->mesh.bounds = bounds_of(scene->terrain->mesh.positions);
       chunk_terrain(*scene->terrain);
       if (scene->terrain->heightmap) scene->terrain->heightmap->origin.x += offset.x;
       s.scene = scene;
       s.camera.position += offset;
     },
     nullptr},
    {"flat earth", SetupValue::None,  // and a homogeneous atmosphere: R = H = 1e9 m
     [](FrameSpec& s, double) {
       s.atmosphere.ground_radius = 1e9;
       s.atmosphere.top_radius = 1e9 + 60000;
       s.atmosphere.rayleigh_scale_height = 1e9;
       s.atmosphere.mie_scale_height = 1e9;
     },
     nullptr},
    {"output size", SetupValue::Count,  // square, pixels
     [](FrameSpec& s, double n) { s.width = s.height = uint32_t(n); }, nullptr},
};

// The method families a case states bounds for, and whether it must.
struct BoundField {
  const char* family;
  double StabilityBounds::*member;
  bool required;
};
const BoundField kBoundFields[] = {
    {"subtract", &StabilityBounds::subtract, true},
    {"subtract32", &StabilityBounds::subtract32, false},  // absent: the subtract bound
    {"fullvolume", &StabilityBounds::fullvolume, true},
    {"raymarch", &StabilityBounds::raymarch, true},
    {"froxel", &StabilityBounds::froxel, true},
    {"epipolar", &StabilityBounds::epipolar, true},
};

// "a, b, c": the names of a table's rows.
template <class Row, size_t N>
std::string name_list(const Row (&rows)[N], const char* Row::*name) {
  std::string list;
  for (const Row& r : rows) list += (list.empty() ? "" : ", ") + std::string(r.*name);
  return list;
}

template <class Row, size_t N>
const Row* find_row(const Row (&rows)[N], const char* Row::*name, const std::string& key) {
  for (const Row& r : rows)
    if (key == r.*name) return &r;
  return nullptr;
}

// Reads the cases' file; every problem fails with the file, the case and the field.
class CasesFileReader {
 public:
  explicit CasesFileReader(std::string file) : file_(std::move(file)) {}

  std::vector<StabilityCase> read(const json& root) {
    where_.clear();
    require_object(root, "the file");
    check_keys(root, "the file", {"about", "family_notes", "cases"});
    if (root.contains("about")) require_string(root["about"], "about");
    if (root.contains("family_notes")) {
      const json& notes = root["family_notes"];
      require_object(notes, "family_notes");
      for (const auto& [family, note] : notes.items()) {
        require_family(family, "family_notes");
        require_string(note, "family_notes." + family);
      }
    }
    const json& list = field(root, "cases", json::value_t::array, "an array");
    if (list.empty()) fail("cases", "no cases");
    std::vector<StabilityCase> cases;
    for (size_t i = 0; i < list.size(); ++i) {
      where_ = "case " + std::to_string(i + 1);
      cases.push_back(read_case(list[i]));
      for (size_t k = 0; k + 1 < cases.size(); ++k)
        if (cases[k].name == cases.back().name)
          fail("name",
               "\"" + cases.back().name + "\" is also case " + std::to_string(k + 1) + "'s");
    }
    return cases;
  }

  [[noreturn]] void fail(const std::string& field, const std::string& problem) const {
    std::string at = file_ + ": ";
    if (!where_.empty()) at += where_ + ": ";
    throw std::runtime_error(at + field + ": " + problem);
  }

 private:
  StabilityCase read_case(const json& k) {
    require_object(k, "the case");
    // Named in every message about it once it has a name.
    if (k.contains("name") && k["name"].is_string() && !k["name"].get<std::string>().empty())
      where_ += " (\"" + k["name"].get<std::string>() + "\")";
    check_keys(k, "the case",
               {"name", "scene", "setup", "value", "slow", "empty_shielded_volume", "bounds",
                "shafts_effect", "notes", "known_over_bound"});
    StabilityCase c;
    c.name = field(k, "name", json::value_t::string, "a string").get<std::string>();
    if (c.name.empty()) fail("name", "is empty");
    c.scene = field(k, "scene", json::value_t::string, "a string").get<std::string>();
    const std::string setup_name =
        field(k, "setup", json::value_t::string, "a string").get<std::string>();
    const CaseSetup* setup = find_row(kCaseSetups, &CaseSetup::name, setup_name);
    if (!setup)
      fail("setup", "unknown setup \"" + setup_name +
                        "\" (known: " + name_list(kCaseSetups, &CaseSetup::name) + ")");
    const double value = read_value(k, *setup);
    c.modify = [modify = setup->modify, value](FrameSpec& s) { modify(s, value); };
    c.check = setup->check;
    if (k.contains("slow")) c.slow = require_bool(k["slow"], "slow");
    if (k.contains("empty_shielded_volume"))
      c.empty_shielded_volume = require_bool(k["empty_shielded_volume"], "empty_shielded_volume");
    c.bounds = read_bounds(field(k, "bounds", json::value_t::object, "an object"));
    if (k.contains("shafts_effect") && !(require_number(k["shafts_effect"], "shafts_effect") >= 0))
      fail("shafts_effect", "must not be negative, is " + k["shafts_effect"].dump());
    if (k.contains("notes")) require_string(k["notes"], "notes");
    if (k.contains("known_over_bound")) read_known(k["known_over_bound"], c);
    return c;
  }

  double read_value(const json& k, const CaseSetup& setup) const {
    const std::string about = "the setup \"" + std::string(setup.name) + "\" takes ";
    if (setup.value == SetupValue::None) {
      if (k.contains("value")) fail("value", about + "no value");
      return 0.0;
    }
    if (!k.contains("value")) fail("value", "missing field (" + about + "one)");
    const double v = require_number(k["value"], "value");
    if (setup.value == SetupValue::Count &&
        !(v >= 1 && v <= double(UINT32_MAX) && v == std::floor(v)))
      fail("value", "must be a positive integer, is " + k["value"].dump());
    return v;
  }

  StabilityBounds read_bounds(const json& b) const {
    for (const auto& entry : b.items()) require_family(entry.key(), "bounds");
    StabilityBounds out;
    for (const BoundField& f : kBoundFields) {
      const std::string at = std::string("bounds.") + f.family;
      if (!b.contains(f.family)) {
        if (f.required) fail(at, "missing field");
        continue;
      }
      const json& entry = b[f.family];
      require_object(entry, at);
      check_keys(entry, at, {"bound", "reason"});
      for (const char* key : {"bound", "reason"})
        if (!entry.contains(key)) fail(at + "." + key, "missing field");
      const double bound = require_number(entry["bound"], at + ".bound");
      if (!(bound > 0 && std::isfinite(bound)))
        fail(at + ".bound", "must be a positive relative RMSE, is " + entry["bound"].dump());
      if (require_string(entry["reason"], at + ".reason").empty())
        fail(at + ".reason", "is empty: say where the bound comes from");
      out.*f.member = bound;
    }
    return out;
  }

  void read_known(const json& known, StabilityCase& c) const {
    require_object(known, "known_over_bound");
    check_keys(known, "known_over_bound", {"methods", "reason"});
    const json& methods =
        field(known, "methods", json::value_t::array, "an array", "known_over_bound.");
    if (methods.empty()) fail("known_over_bound.methods", "is empty");
    for (const json& m : methods)
      c.known_over_bound.push_back(require_family(require_string(m, "known_over_bound.methods"),
                                                  "known_over_bound.methods"));
    c.known_reason = field(known, "reason", json::value_t::string, "a string", "known_over_bound.")
                         .get<std::string>();
    if (c.known_reason.empty()) fail("known_over_bound.reason", "is empty: say why");
  }

  // `object[key]`, which must be there and of `type` (said as `what`).
  const json& field(const json& object, const char* key, json::value_t type, const char* what,
                    const std::string& prefix = "") const {
    if (!object.contains(key)) fail(prefix + key, "missing field");
    const json& v = object[key];
    if (v.type() != type) wrong_type(v, prefix + key, what);
    return v;
  }
  [[noreturn]] void wrong_type(const json& v, const std::string& at, const char* what) const {
    fail(at, std::string("must be ") + what + ", is " + v.type_name() + " " + v.dump());
  }
  void require_object(const json& v, const std::string& at) const {
    if (!v.is_object()) wrong_type(v, at, "an object");
  }
  std::string require_string(const json& v, const std::string& at) const {
    if (!v.is_string()) wrong_type(v, at, "a string");
    return v.get<std::string>();
  }
  double require_number(const json& v, const std::string& at) const {
    if (!v.is_number()) wrong_type(v, at, "a number");
    return v.get<double>();
  }
  bool require_bool(const json& v, const std::string& at) const {
    if (!v.is_boolean()) wrong_type(v, at, "true or false");
    return v.get<bool>();
  }
  const std::string& require_family(const std::string& family, const std::string& at) const {
    if (!find_row(kBoundFields, &BoundField::family, family))
      fail(at, "unknown method family \"" + family +
                   "\" (known: " + name_list(kBoundFields, &BoundField::family) + ")");
    return family;
  }
  void check_keys(const json& object, const std::string& at,
                  std::initializer_list<const char*> known) const {
    for (const auto& entry : object.items()) {
      if (std::none_of(known.begin(), known.end(),
                       [&](const char* k) { return entry.key() == k; })) {
        std::string list;
        for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(at, "unknown key \"" + entry.key() + "\" (known: " + list + ")");
      }
    }
  }

  std::string file_;
  std::string where_;  // "case N (\"name\")", or empty at the file's top level
};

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

std::vector<StabilityCase> load_stability_cases(const std::filesystem::path& file) {
  CasesFileReader reader(file.string());
  std::ifstream in(file);
  if (!in) reader.fail("the file", "cannot be read");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::parse_error& e) {
    reader.fail("the file", std::string("is not JSON: ") + e.what());
  }
  return reader.read(root);
}

std::vector<StabilityCase> stability_cases() {
  const std::optional<std::filesystem::path> file = find_data_file(kStabilityCasesFile);
  if (!file)
    throw std::runtime_error(std::string(kStabilityCasesFile) +
                             ": not found (in the working directory, the installed data or the "
                             "source tree)");
  return load_stability_cases(*file);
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
  md << "Every case of `engine/app/stability_cases.json` rendered by every shafts method at 64x36 "
        "(unless "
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
