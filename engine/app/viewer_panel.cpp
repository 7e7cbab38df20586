#include "engine/app/viewer_panel.h"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <stdexcept>

#include "engine/app/settings.h"
#include "engine/scene/frame_spec.h"
#include "engine/scene/shaft_methods.h"
#include "passes/shafts_cull.h"

namespace shafts {
namespace {

// A control of one of the registry's settings: the widget its type calls
// for (Int, Number: a slider; OnOff, Switch: a check box; Choice of two: a
// check box for `checked`), its value read and written through
// the setting's accessors, so that what the panel shows is what the final
// view prints.
struct SettingControl {
  const char* setting;  // its name in frame_settings()
  const char* label;
  // The slider's range where the panel's is narrower than the setting's;
  // a value typed in (Ctrl+click) is kept within the setting's.
  struct Range {
    double min, max;
  };
  std::optional<Range> range = std::nullopt;
  const char* format = nullptr;  // none: Dear ImGui's default (%d, %.3f)
  bool logarithmic = false;
  const char* checked = "on";  // a Choice's value the check box stands for
};

const Setting& registry_setting(const char* name) {
  const Setting* s = find_setting(name);
  if (!s)
    throw std::logic_error(std::string("view: the panel's setting '") + name +
                           "' is not in the registry");
  return *s;
}

// Exact for every double (strtod gives it back), as the registry spells numbers.
std::string number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void apply_value(const Setting& s, FrameSpec& frame, const std::string& value) {
  std::vector<std::string> values{value};
  s.access.apply(frame, values, SettingValues{{s.name, values}});
}

// The two-choice setting's other value than `checked`.
const std::string& other_choice(const Setting& s, const std::string& checked) {
  if (s.choices.size() != 2)
    throw std::logic_error(std::string("view: the panel's check box for '") + s.name +
                           "' needs a setting of two choices");
  return s.choices[0] == checked ? s.choices[1] : s.choices[0];
}

void setting_control(FrameSpec& frame, const SettingControl& c) {
  const Setting& s = registry_setting(c.setting);
  const std::string value = s.access.get(frame).front();
  const double lo = c.range ? c.range->min : s.min, hi = c.range ? c.range->max : s.max;
  switch (s.type) {
    case SettingType::Int: {
      int v = int(std::strtod(value.c_str(), nullptr));
      if (ImGui::SliderInt(c.label, &v, int(lo), int(hi), c.format ? c.format : "%d"))
        apply_value(s, frame, std::to_string(std::clamp(v, int(s.min), int(s.max))));
      return;
    }
    case SettingType::Number: {
      float v = float(std::strtod(value.c_str(), nullptr));
      if (ImGui::SliderFloat(c.label, &v, float(lo), float(hi), c.format ? c.format : "%.3f",
                             c.logarithmic ? ImGuiSliderFlags_Logarithmic : 0))
        apply_value(s, frame, number_text(std::clamp(double(v), s.min, s.max)));
      return;
    }
    case SettingType::OnOff:
    case SettingType::Switch: {
      bool on = value == "on";
      if (ImGui::Checkbox(c.label, &on)) apply_value(s, frame, on ? "on" : "off");
      return;
    }
    case SettingType::Choice: {
      bool on = value == c.checked;
      if (ImGui::Checkbox(c.label, &on))
        apply_value(s, frame, on ? std::string(c.checked) : other_choice(s, c.checked));
      return;
    }
    case SettingType::Vec3:
    case SettingType::ImageFormat:
      break;
  }
  throw std::logic_error(std::string("view: the panel has no control for '") + s.name + "'");
}

// The method that differs from `m` only in its shielded sum's precision (the
// fp16/fp32 pair), if one does.
const ShaftMethodTraits* precision_partner(const ShaftMethodTraits& m) {
  for (const ShaftMethodTraits& t : kShaftMethodTraits)
    if (t.passes == m.passes && t.fp32_sum != m.fp32_sum) return &t;
  return nullptr;
}

// The registry's setting of the field that a method's count goes into
// (shaft_count): the whole-number setting whose value follows that field,
// found once per method, so that a method's count slider needs no table of
// its own. None for a count no setting gives (the ray march's steps).
const Setting* count_setting(ShaftMethod m) {
  static std::map<ShaftMethod, const Setting*> found;
  if (auto it = found.find(m); it != found.end()) return it->second;
  const Setting*& out = found[m];
  FrameSpec probe, moved;
  uint32_t* n = shaft_count(moved, m);
  if (!n) return out = nullptr;
  *n += 1;
  for (const Setting& s : frame_settings())
    if (s.type == SettingType::Int && s.access.get(probe) != s.access.get(moved)) return out = &s;
  return out = nullptr;
}

// The setting's name as the panel labels it: "froxel_depth" -> "froxel depth".
std::string setting_label(const Setting& s) {
  std::string label = s.name;
  std::replace(label.begin(), label.end(), '_', ' ');
  return label;
}

// Shaft settings (FrameSpec::shaft_method, shaft_slices, shaft_density;
// passes/shafts.h).
void shaft_controls(FrameSpec& s) {
  if (ImGui::BeginCombo("shaft method", shaft_method_traits(s.shaft_method).label)) {
    for (const ShaftMethodTraits& t : kShaftMethodTraits)
      if (ImGui::Selectable(t.label, t.method == s.shaft_method)) s.shaft_method = t.method;
    ImGui::EndCombo();
  }
  // A reduced shaft scale (--shaft-scale) is for the methods that take it
  // (shaft_scale_problem): another method chosen here renders at full scale.
  if (!shaft_method_traits(s.shaft_method).reduced_scale) s.shaft_scale = 1.0;
  if (const ShaftMethodTraits* partner = precision_partner(shaft_method_traits(s.shaft_method))) {
    bool fp32 = shaft_method_traits(s.shaft_method).fp32_sum;
    if (ImGui::Checkbox("fp32 accumulation", &fp32)) s.shaft_method = partner->method;
  }
  const ShaftMethodTraits& method = shaft_method_traits(s.shaft_method);
  // The slices' slider is there for every method; a method drawn at another
  // count (the froxels' grid depth, the epipolar line's samples) has its own
  // below it.
  setting_control(s, {"shaft_slices", "shaft slices", SettingControl::Range{1, 512}});
  if (const Setting* count = count_setting(method.method);
      count && count != &registry_setting("shaft_slices")) {
    const std::string label = setting_label(*count);
    setting_control(s, {count->name, label.c_str()});
  }
  // Epipolar sampling's marches classified by min/max trees of the shadow
  // map (--epipolar-trees): the same image at another cost, which the pass
  // timings below show.
  if (method.passes == ShaftPasses::Epipolar)
    setting_control(s, {"epipolar_trees", "min/max trees"});
  // I_v of the slice methods (README: I_v's density): the paper's constant
  // density, or beyond the paper each sample's own.
  setting_control(s, {.setting = "shaft_density",
                      .label = "I_v at the local density",
                      .checked = shaft_density_name(ShaftDensity::Local)});
  // Interleaved slab offsets and the shafts' blur (--slice-offsets).
  if (method.slab_offsets)
    setting_control(s, {.setting = "slice_offsets",
                        .label = "interleaved slices",
                        .checked = slice_offsets_name(SliceOffsets::Interleaved)});
  // The cull mask (--no-shaft-culling turns it off): the same image at
  // another cost, which the pass timings below show. Offered only where the
  // mask would be used (shafts_cull_applies: a method that takes it at full
  // shaft scale, with an occluder), so the box never toggles something the
  // frame ignores.
  FrameSpec culled = s;
  culled.shaft_cull = true;
  if (shafts_cull_applies(culled)) setting_control(s, {"shaft_cull", "cull lit slice fragments"});
}

void resolution_controls(const PanelView& view, const PanelEdits& edits) {
  const ShownFrame& shown = view.shown;
  if (shown.width)
    ImGui::Text("shown: scale %.3f (%ux%u), %s", shown.scale, shown.width, shown.height,
                shown.moving ? "moving" : "still");
  RenderScaleController& control = *edits.scale_control;
  bool reduce = control.budget_ms() > 0;
  if (ImGui::Checkbox("reduce while moving", &reduce))
    control.set_budget_ms(reduce ? *edits.budget_ms : 0);
  float budget = float(*edits.budget_ms);
  if (!reduce) ImGui::BeginDisabled();
  if (ImGui::SliderFloat("frame budget", &budget, 10.f, 5000.f, "%.0f ms",
                         ImGuiSliderFlags_Logarithmic)) {
    *edits.budget_ms = budget;
    control.set_budget_ms(*edits.budget_ms);
  }
  if (!reduce) ImGui::EndDisabled();
  if (double full_ms = control.predicted_ms(1); full_ms > 0)
    ImGui::Text("next moving scale %.3f; full frame ~%.0f ms", control.scale(), full_ms);
}

void pass_times(const PanelView& view) {
  double total = 0;
  for (const std::string& name : view.times->pass_order) {
    const PassStat& p = view.times->passes.at(name);
    if (!p.seen) continue;
    ImGui::Text("%-22s %8.3f  avg %8.3f", name.c_str(), p.last, p.avg);
    total += p.last;
  }
  ImGui::Text("%-22s %8.3f", "total", total);
  if (!view.timestamps) ImGui::TextDisabled("(no timestamps on this device)");
}

void sun_and_view_controls(const PanelView& view, ViewSettings& settings, FrameSpec& frame) {
  float alt = float(settings.sun_altitude_deg), az = float(settings.sun_azimuth_deg);
  if (ImGui::SliderFloat("sun altitude", &alt, -10.f, 90.f, "%.2f deg"))
    settings.sun_altitude_deg = alt;
  if (ImGui::SliderFloat("sun azimuth", &az, -180.f, 180.f, "%.2f deg"))
    settings.sun_azimuth_deg = az;
  setting_control(frame, {.setting = "exposure",
                          .label = "exposure",
                          .range = SettingControl::Range{0.01, 1000},
                          .format = "%.3f",
                          .logarithmic = true});
  float fov = float(settings.fov_deg);
  if (ImGui::SliderFloat("fov", &fov, 5.f, 120.f, "%.1f deg")) settings.fov_deg = fov;
  setting_control(frame, {"sun_disc", "sun disc"});
  float speed = float(settings.speed);
  if (ImGui::SliderFloat("speed", &speed, 0.1f, 10000.f, "%.1f m/s", ImGuiSliderFlags_Logarithmic))
    settings.speed = speed;
  ImGui::Text("camera %.1f, %.1f, %.1f m", view.camera_position.x, view.camera_position.y,
              view.camera_position.z);
}

void method_and_pass_controls(ViewSettings& settings, FrameSpec& frame) {
  shaft_controls(frame);
  setting_control(frame, {"cloud_slices", "cloud slices", SettingControl::Range{1, 512}});
  setting_control(frame, {"cloud_ambient", "cloud ambient", SettingControl::Range{0, 4}});
  setting_control(frame, {"terrain_ambient", "terrain ambient", SettingControl::Range{0, 1}});
  bool has_terrain = frame.has_terrain(), has_clouds = frame.has_clouds();
  if (!has_terrain) ImGui::BeginDisabled();
  ImGui::Checkbox("terrain + shadow map", &settings.terrain);
  ImGui::SameLine();
  setting_control(frame, {"surface_shadows", "surface shadows"});
  if (!has_terrain) ImGui::EndDisabled();
  if (!has_clouds) ImGui::BeginDisabled();
  ImGui::Checkbox("clouds", &settings.clouds);
  if (!has_clouds) ImGui::EndDisabled();
}

void shader_reload_controls(const PanelView& view, const PanelEdits& edits) {
  ImGui::TextWrapped("%s", view.reload->status.c_str());
  if (edits.rebuild_shaders && ImGui::Button("rebuild all (F5)")) edits.rebuild_shaders();
  if (!view.reload->error.empty())
    ImGui::TextColored(ImVec4(1.f, 0.35f, 0.3f, 1.f), "%s", view.reload->error.c_str());
}

}  // namespace

void draw_panel(const PanelView& view, const PanelEdits& edits) {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(340, 0), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("shafts (F1 hides)");
  const FrameTimes& t = *view.times;
  ImGui::Text("%s  %ux%u", view.scene.c_str(), view.width, view.height);
  ImGui::Text("frame %.1f ms (%.1f fps)  render %.1f ms", t.frame_ms_avg,
              t.frame_ms_avg > 0 ? 1000.0 / t.frame_ms_avg : 0.0, t.wall_ms_avg);
  if (ImGui::CollapsingHeader("Resolution", ImGuiTreeNodeFlags_DefaultOpen))
    resolution_controls(view, edits);
  if (ImGui::CollapsingHeader("GPU ms per pass", ImGuiTreeNodeFlags_DefaultOpen)) pass_times(view);
  if (ImGui::CollapsingHeader("Sun and view", ImGuiTreeNodeFlags_DefaultOpen))
    sun_and_view_controls(view, *edits.settings, *edits.frame);
  if (ImGui::CollapsingHeader("Method and passes", ImGuiTreeNodeFlags_DefaultOpen))
    method_and_pass_controls(*edits.settings, *edits.frame);
  if (ImGui::CollapsingHeader("Shaders", ImGuiTreeNodeFlags_DefaultOpen))
    shader_reload_controls(view, edits);
  if (ImGui::Button("screenshot (F12)")) *edits.screenshot_requested = true;
  if (!view.status->empty()) ImGui::TextWrapped("%s", view.status->c_str());
  ImGui::End();
}

}  // namespace shafts
