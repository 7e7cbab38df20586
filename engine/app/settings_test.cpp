// The settings registry (settings.h): every setting reaches every front end
// generated from it, and comes back unchanged through each.
#include "engine/app/settings.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "engine/scene/scene.h"

namespace shafts {
namespace {

using nlohmann::json;

const std::string kValley = std::string(SHAFTS_SOURCE_DIR) + "/scenes/valley.gltf";
const std::string kCumulus = std::string(SHAFTS_SOURCE_DIR) + "/scenes/cumulus.gltf";

// A value of each setting other than the sample scene's, as `render` takes
// it ("" for a switch: the flag alone). A setting added to the registry
// without one fails EveryFrontEndHasEverySetting.
const std::map<std::string, std::string>& test_values() {
  static const std::map<std::string, std::string> v = {
      {"width", "320"},
      {"height", "200"},
      {"projection", "fisheye"},
      {"fov", "50"},
      {"camera_altitude", "30"},
      {"camera_position", "1,50,2"},
      {"camera_forward", "1,0,0"},
      {"camera_up", "0,0.8,0.6"},
      {"sun_altitude", "25"},
      {"sun_azimuth", "40"},
      {"sun_disc", "off"},
      {"exposure", "4"},
      {"shaft_method", "epipolar"},
      {"shaft_slices", "40"},
      {"shaft_density", "constant"},
      {"shaft_scale", "0.5"},
      {"slice_offsets", "midpoint"},
      {"froxel_depth", "64"},
      {"epipolar_samples", "64"},
      {"epipolar_trees", "on"},
      {"cloud_slices", "20"},
      {"cloud_ambient", "0.5"},
      {"terrain_ambient", "0.25"},
      {"shadow_map_size", "256"},
      {"terrain", ""},
      {"clouds", ""},
      {"surface_shadows", ""},
      {"shaft_cull", ""},
      {"image_formats", "shafts_shielded=R32G32B32A32_SFLOAT"},
      {"aliasing", "off"},
  };
  return v;
}

// The settings the batch has no key for: the camera's vectors (a manifest
// varies its altitude), the pass toggles and the cost-only switches.
const std::set<std::string> kCommandLineOnly = {
    "camera_position", "camera_forward",  "camera_up",  "terrain",
    "clouds",          "surface_shadows", "shaft_cull", "aliasing"};

std::vector<std::string> args_of(const Setting& s, const std::string& value) {
  if (s.type == SettingType::Switch) return {s.option};
  return {s.option, value};
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

SettingValues parse(const std::vector<std::string>& args) {
  cli::Command c{"render", "", "", 0, {}, {}};
  SettingValues values;
  DeviceOptions device;
  add_frame_options(c, values, device);
  EXPECT_TRUE(cli::parse(c, args));
  return values;
}

// The manifest's spelling of a value `render` takes as `text`.
json batch_value(const Setting& s, const std::string& text) {
  if (s.type == SettingType::Int) return std::stoll(text);
  if (s.type == SettingType::Number) return std::stod(text);
  return text;
}

bool same_frame(FrameSpec a, const FrameSpec& b) {
  if (a.has_terrain() != b.has_terrain() || a.has_clouds() != b.has_clouds()) return false;
  a.scene = b.scene;  // each load is its own Scene
  return a == b;
}

const Setting& holder(const Setting& s) { return *s.covered_by ? *find_setting(s.covered_by) : s; }

// What each round trip starts from: the sun and the field of view as angles
// in degrees, as the command line and the viewer make them. (A scene's own
// sun direction and yfov need not be made of degrees, and then the final
// view's angles make them only to an ulp or so.)
const std::vector<std::string> kAngles = {"--sun-altitude", "30", "--sun-azimuth", "10",
                                          "--fov",          "40"};

// The record's value of `s` as the command line spells it: numbers as
// numbers (the record's angles are unrounded), the rest as text.
std::vector<double> record_numbers(const json& v) {
  if (v.is_number()) return {v.get<double>()};
  std::vector<double> out;
  for (const json& x : v) out.push_back(x.get<double>());
  return out;
}
std::vector<double> text_numbers(std::string text) {
  std::replace(text.begin(), text.end(), ',', ' ');
  std::istringstream in(text);
  std::vector<double> out;
  for (double x; in >> x;) out.push_back(x);
  return out;
}
void expect_record_holds(const Setting& s, const json& v, const std::vector<std::string>& texts) {
  switch (s.type) {
    case SettingType::Int:
    case SettingType::Number:
    case SettingType::Vec3: {
      std::vector<double> got = record_numbers(v), want = text_numbers(texts.at(0));
      ASSERT_EQ(got.size(), want.size()) << s.name;
      for (size_t i = 0; i < got.size(); ++i)
        EXPECT_NEAR(got[i], want[i], 1e-12 * std::max(1.0, std::abs(want[i]))) << s.name;
      break;
    }
    case SettingType::OnOff:
    case SettingType::Switch:
      EXPECT_EQ(v.get<bool>() ? "on" : "off", texts.at(0)) << s.name;
      break;
    case SettingType::Choice:
      EXPECT_EQ(v.get<std::string>(), texts.at(0)) << s.name;
      break;
    case SettingType::ImageFormat: {
      std::vector<std::string> items;
      for (const json& pair : v)
        items.push_back(pair[0].get<std::string>() + "=" + pair[1].get<std::string>());
      EXPECT_EQ(items, texts) << s.name;
      break;
    }
  }
}

// `args` (every setting in `checked` among them) through each front end:
// render's options make frame A; its record holds each checked setting's
// value as A has it; its final view makes A again; a manifest with the same
// values makes A again.
void expect_round_trip(const std::string& scene, const std::vector<std::string>& args,
                       const std::vector<const Setting*>& checked) {
  std::string what;
  for (const std::string& a : args) what += " " + a;
  SCOPED_TRACE("render" + what);
  std::vector<std::string> all = kAngles;
  all.insert(all.end(), args.begin(), args.end());
  SettingValues given = parse(all);
  const FrameSpec a = make_frame_spec(given, scene);
  const FrameSpec scene_frame = make_frame_spec(parse(kAngles), scene);
  EXPECT_FALSE(same_frame(a, scene_frame)) << "the options change nothing";

  json record, scene_record;
  add_settings_to_record(record, a);
  add_settings_to_record(scene_record, scene_frame);
  const std::string view = final_view_args(a, scene_frame);
  for (const Setting* s : checked) {
    const Setting& h = holder(*s);
    json::json_pointer at(h.record);
    ASSERT_TRUE(record.contains(at)) << s->name << ": not in the record";
    EXPECT_NE(record[at], scene_record[at]) << s->name << ": the record does not change";
    expect_record_holds(h, record[at], h.access.get(a));
    EXPECT_NE((" " + view + " ").find(std::string(" ") + h.option + " "), std::string::npos)
        << s->name << ": not in the final view " << view;
  }
  FrameSpec from_view = make_frame_spec(parse(split(view)), scene);
  EXPECT_TRUE(same_frame(from_view, a)) << "the final view " << view << " makes another frame";

  json manifest = {{"sun_altitude", 30}, {"sun_azimuth", 10}, {"fov", 40}};
  for (const Setting* s : checked)
    if (*s->batch.key) manifest[s->batch.key] = batch_value(*s, given.at(s->name).back());
  if (std::all_of(checked.begin(), checked.end(), [](const Setting* s) { return *s->batch.key; })) {
    FrameSpec from_batch = spec_from_scene(std::make_shared<Scene>(load_scene(scene)));
    apply_settings(from_batch, settings_from_batch(manifest));
    EXPECT_TRUE(same_frame(from_batch, a))
        << "the manifest " << manifest.dump() << " makes another frame";
  }
}

TEST(Settings, EverySettingRoundTripsThroughEveryFrontEnd) {
  for (const Setting& s : frame_settings()) {
    auto v = test_values().find(s.name);
    ASSERT_NE(v, test_values().end()) << s.name;
    // A reduced shaft scale is for the subtract methods (valley's is subtract).
    expect_round_trip(std::string(s.name) == "clouds" ? kCumulus : kValley, args_of(s, v->second),
                      {&s});
  }
}

// All at once, the settings applied together among them (the sun's angles,
// the camera's vectors and altitude): a subtract method, which takes every
// shaft setting's value.
TEST(Settings, AllSettingsAtOnceRoundTrip) {
  std::vector<std::string> args;
  std::vector<const Setting*> checked;
  for (const Setting& s : frame_settings()) {
    std::string value = test_values().at(s.name);
    if (std::string(s.name) == "shaft_method") value = "subtract32";
    if (std::string(s.name) == "clouds") continue;  // valley has none
    for (const std::string& a : args_of(s, value)) args.push_back(a);
    // The altitude is the position's y, which the position then also sets.
    if (std::string(s.name) != "camera_altitude") checked.push_back(&s);
  }
  expect_round_trip(kValley, args, checked);
}

// A sun and a field of view the final view must spell so that they come back
// bit for bit (the angles are not stored as given).
TEST(Settings, FinalViewGivesBackTheSunAndFieldOfViewExactly) {
  auto again = [](const FrameSpec& a) {
    return make_frame_spec(parse(split(final_view_args(a, sky_frame()))), std::nullopt);
  };
  for (const char* alt : {"0.1", "33.3", "-5", "89.9"})
    for (const char* az : {"0", "-170.25", "359", "12.345678"}) {
      SCOPED_TRACE(std::string(alt) + " " + az);
      FrameSpec a = make_frame_spec(parse({"--sun-altitude", alt, "--sun-azimuth", az}), {});
      EXPECT_EQ(again(a).sun_direction, a.sun_direction);
    }
  for (const char* fov : {"1.5", "33.3", "60", "170", "12.345678"}) {
    FrameSpec a = make_frame_spec(parse({"--fov", fov}), {});
    EXPECT_EQ(again(a).camera.yfov, a.camera.yfov) << fov;
  }
}

TEST(Settings, EveryFrontEndHasEverySetting) {
  std::set<std::string> names, options, keys, parts;
  std::set<int> orders;
  cli::Command c{"render", "", "", 0, {}, {}};
  SettingValues values;
  DeviceOptions device;
  add_frame_options(c, values, device);
  const std::string help = cli::help_text(c);
  for (const Setting& s : frame_settings()) {
    SCOPED_TRACE(s.name);
    EXPECT_TRUE(names.insert(s.name).second) << "declared twice";
    EXPECT_TRUE(options.insert(s.option).second) << "its option is another's";
    EXPECT_TRUE(test_values().count(s.name))
        << "no value in test_values(): the round trip skips it";
    // render's, graph's and view's options (add_frame_options; tests/cli_test.cpp
    // checks the commands' help).
    EXPECT_NE(help.find(std::string("  ") + s.option), std::string::npos);
    // The batch's keys, each with its own image-name part.
    if (kCommandLineOnly.count(s.name)) {
      EXPECT_STREQ(s.batch.key, "") << "a batch key, yet listed as command-line only";
    } else {
      EXPECT_STRNE(s.batch.key, "") << "no batch key (or add it to kCommandLineOnly)";
      EXPECT_TRUE(keys.insert(s.batch.key).second) << "its batch key is another's";
      EXPECT_TRUE(orders.insert(s.batch.order).second) << "its batch order is another's";
      if (*s.batch.name_part) {
        EXPECT_TRUE(parts.insert(s.batch.name_part).second) << "its name part is another's";
      }
    }
    // The record and the final view, or the setting whose field holds it.
    const Setting& h = holder(s);
    EXPECT_STRNE(h.record, "") << "not in the record";
    FrameSpec with_format;
    with_format.image_formats = {{"sky", "R32G32B32A32_SFLOAT"}};
    EXPECT_TRUE(h.access.get && !h.access.get(with_format).empty()) << "not in the final view";
    if (*s.covered_by) {
      EXPECT_STREQ(s.record, "");
    }
  }
}

// The bench's sweep options take what `render` takes, a list of it.
TEST(Settings, SweepOptionsCheckAsRenderDoes) {
  for (const Setting& s : frame_settings()) {
    if (!*s.sweep.option) continue;
    SCOPED_TRACE(s.name);
    std::string value = test_values().at(s.name);
    if (s.type == SettingType::Switch) value = "off";
    EXPECT_EQ(check_setting_value(s, s.sweep.option, value),
              check_setting_value(s, s.option, s.type == SettingType::Switch ? "" : value));
    EXPECT_THROW(check_setting_value(s, s.sweep.option, "nonsense"), cli::UsageError);
  }
}

}  // namespace
}  // namespace shafts
