// The settings of a frame, each declared once (settings.cpp): its option,
// value, range or choices, help and default text, whether a scene may set
// it, its batch key and image-name part, where the batch record keeps it and
// the bench's sweep of it. The front ends are generated from the one table:
// the frame options of `render`, `graph` and `view`, the batch keys, the
// record's `frame`, the viewer's final view and the bench's sweep options
// and configuration labels. Adding a setting is one entry there plus its use
// in a pass.
#pragma once
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/app/cli.h"
#include "engine/frame/frame.h"
#include "engine/vk/device.h"

namespace shafts {

enum class SettingType {
  Int,          // a whole number in [min, max]
  Number,       // a number in [min, max]
  Choice,       // one of `choices`
  OnOff,        // on|off
  Switch,       // on unless `--no-...` is given (a flag without a value)
  Vec3,         // X,Y,Z
  ImageFormat,  // NAME=FORMAT, repeatable
};

// Settings as given: each setting's name -> its values as the command line
// spells them after checking ("83", "0.5", "on", "1,2,3"); one value, the
// last given, except for a repeatable setting.
using SettingValues = std::map<std::string, std::vector<std::string>>;

// How a setting reads and writes a frame.
struct SettingAccess {
  // The frame's value as the command line spells it (one per item for a
  // repeatable setting; none: held by the setting `covered_by` names).
  std::function<std::vector<std::string>(const FrameSpec&)> get;
  // Sets `values` (checked, as get spells them) in the frame; `all` are
  // every setting given, for settings applied together (the sun's angles).
  // None: applied to the scene as it is loaded (make_frame_spec).
  std::function<void(FrameSpec&, const std::vector<std::string>& values, const SettingValues& all)>
      apply;
  // The record's value, where it is not the value get spells (the angles,
  // unrounded).
  std::function<nlohmann::json(const FrameSpec&)> record;
};

// A batch manifest's key for a setting.
struct BatchKey {
  const char* key = "";  // "": none
  // The place in the image name and in the product of variants (the last
  // varies fastest); the keys are ordered by it.
  int order = 0;
  const char* name_part = "";  // the name's prefix for the value: "alt" -> valley_alt9
};

// The bench's sweep of a setting (`bench --slices 8,16`): a comma list of the
// setting's values, with the bench's own help and default (its defaults are
// the paper's, not `render`'s).
struct SettingSweep {
  const char* option = "";  // "": not swept
  const char* value_name = "";
  const char* help = "";
  const char* default_text = "";
  // A configuration's label word for its value ("scale=0.5", "trees"), ""
  // where the label leaves it out.
  std::function<std::string(const std::string& value)> label;
};

struct Setting {
  const char* name;  // "shaft_slices"
  const char* option;
  const char* value_name = "";  // "N"; "" for a Switch
  std::string help;
  std::string default_text;  // what --help prints as the default
  SettingType type;
  double min = 0, max = 0;
  std::vector<std::string> choices;  // Choice
  // Whether a scene file may set it (its camera, sun and `render` fields):
  // the final view then always gives it, since the scene's value may differ
  // from the default; the others only where they differ from the scene's.
  bool scene = false;
  BatchKey batch;
  // Where the batch record's `frame` keeps it (a JSON pointer); "": in the
  // field of the setting `covered_by` names (the camera's altitude is its
  // position's y).
  const char* record = "";
  const char* covered_by = "";
  SettingSweep sweep;
  SettingAccess access;
};

// The registry, in the order `render --help` lists the options.
const std::vector<Setting>& frame_settings();
const Setting* find_setting(const std::string& name);

// A value of `s` given as `text` to `option` (the setting's own, or the
// bench's sweep option), checked and spelled as get spells it; throws
// cli::UsageError naming `option`.
std::string check_setting_value(const Setting& s, const std::string& option,
                                const std::string& text);

// The frame options of `render`, `graph` and `view`: the registry's, with
// the device's (--device, --validate) after --exposure, where they always
// were in the help.
void add_frame_options(cli::Command& c, SettingValues& values, DeviceOptions& device);
// --device and --validate, as every command that renders on the device takes them.
void add_device_options(cli::Command& c, DeviceOptions& device);

// Applies `values` to `spec` in registry order (all but the scene's
// toggles, which make_frame_spec applies to the scene).
void apply_settings(FrameSpec& spec, const SettingValues& values);

// A batch item's settings (its manifest keys, checked by the batch; size
// already made width and height) as the values the registry applies.
SettingValues settings_from_batch(const nlohmann::json& settings);

// The frame `render`, `graph` and `view` make: the scene's (none: the
// built-in sky) with `values` on top; with scene_toggles false (the viewer)
// --no-terrain and --no-clouds are left to the caller.
FrameSpec make_frame_spec(const SettingValues& values, const std::optional<std::string>& scene_file,
                          bool scene_toggles = true);

// The options that make `shafts render` draw `spec`: every setting a scene
// may set, and the others where they differ from `scene_frame` (the frame the
// scene file alone makes, spec_from_scene, or the sky's).
std::string final_view_args(const FrameSpec& spec, const FrameSpec& scene_frame);

// The record's `frame` entries of every setting (batch.cpp adds the rest).
void add_settings_to_record(nlohmann::json& frame, const FrameSpec& spec);

// The frame of the built-in sky (no scene): what make_frame_spec starts from.
FrameSpec sky_frame();

}  // namespace shafts
