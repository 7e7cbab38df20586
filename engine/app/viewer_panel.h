// The viewer's Dear ImGui panel (engine/app/README.md, "The viewer"): the frame and pass
// times, the resolution while moving, the sun and the view, the shaft method
// and the passes, the shaders' hot reload. Its controls of the frame's
// settings are the registry's (engine/app/settings.h); those of the shaft
// method follow its traits (engine/scene/shaft_methods.h).
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "engine/app/render_scale.h"
#include "engine/app/viewer_reload.h"
#include "engine/app/viewer_report.h"
#include "engine/frame/frame.h"

namespace shafts {

// What the controls set that is not a FrameSpec field (the others edit the
// viewer's frame itself): the sun's angles and the field of view in degrees,
// as the sliders hold them, the pass toggles (a scene variant) and the fly
// speed.
struct ViewSettings {
  double sun_altitude_deg = 30, sun_azimuth_deg = 0;
  double fov_deg = 60;
  bool terrain = true, clouds = true;
  double speed = 50;  // m/s
};

// The frame on screen: its scale of the full frame and size, and whether it
// was a moving frame's (none before the first: width 0).
struct ShownFrame {
  double scale = 1;
  uint32_t width = 0, height = 0;
  bool moving = false;
};

// What the panel shows and does not change.
struct PanelView {
  std::string scene;               // its name, or "sky"
  uint32_t width = 0, height = 0;  // the full frame's
  const FrameTimes* times = nullptr;
  bool timestamps = true;  // the last frame had per-pass GPU times
  ShownFrame shown;
  glm::dvec3 camera_position{0};
  const HotReload* reload = nullptr;
  const std::string* status = nullptr;  // the last message (screenshot saved, ...)
};

// What the panel changes.
struct PanelEdits {
  ViewSettings* settings = nullptr;
  FrameSpec* frame = nullptr;  // the viewer's frame (all but camera, sun and size)
  RenderScaleController* scale_control = nullptr;
  double* budget_ms = nullptr;  // the budget slider's, kept while the budget is off
  bool* screenshot_requested = nullptr;
  std::function<void()> rebuild_shaders;  // F5; none: no hot reload
};

// Draws the panel (between Dear ImGui's NewFrame and Render).
void draw_panel(const PanelView& view, const PanelEdits& edits);

}  // namespace shafts
