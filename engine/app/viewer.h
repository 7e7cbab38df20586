// `shafts view SCENE`: the interactive viewer. A GLFW window shows the frame
// the renderer makes (the render graph's RGBA16F image, tonemapped by the
// output pass and blitted into the swapchain), with Dear ImGui controls on
// top: sun altitude and azimuth, shaft method (fp16/fp32) and slices, cloud
// slices, per-pass toggles, exposure, field of view, the frame budget and
// the scale in use, and per-pass GPU milliseconds. engine/app/README.md, "The viewer", lists
// the controls.
//
// While the view changes (camera, sun, any control), frames are rendered at
// a reduced scale that holds --frame-budget (engine/app/render_scale.h) and
// blitted upscaled; once it is still, one frame is rendered at full
// resolution and then shown again, UI on top, without a render.
//
// Scripted runs (tests, batch screenshots): --frames N runs N frames (the
// last one at full resolution) and exits, --screenshot OUT.png saves the
// last one (and OUT.exr beside it),
// --script drives the fly camera and settings frame by frame with a fixed
// time step, and the final view is printed as `shafts render` options so
// that the same frame can be rendered offscreen.
//
// Its parts, one file each in engine/app/: viewer_script.h (--script),
// viewer_camera.h (the fly camera), viewer_panel.h (the controls),
// viewer_present.h (the window, presentation, screenshots and the window
// capture), viewer_reload.h (shader hot reload), viewer_report.h (frame
// times and the final view); viewer.cpp runs the loop.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>

#include "engine/app/viewer_script.h"  // parse_view_script: `view` checks --script first
#include "engine/frame/frame.h"
#include "engine/vk/device.h"

namespace shafts {

struct ViewerOptions {
  uint32_t frames = 0;                   // 0: until the window is closed
  std::filesystem::path screenshot;      // --screenshot: the last frame (.png and .exr)
  std::filesystem::path capture_window;  // --capture-window: the last presented image (PNG)
  std::string script;                    // --script (viewer_script.h)
  std::string glsl_dir;                  // --glsl: hot reload sources; "off"; "": find glsl/
  bool vsync = true;                     // FIFO; off: MAILBOX/IMMEDIATE when offered
  bool show_ui = true;                   // F1 toggles
  bool terrain = true, clouds = true;    // the pass toggles' start (--no-terrain, --no-clouds)
  double scale = 1.0;                    // render resolution / window resolution
  double frame_budget_ms = 100;          // --frame-budget: moving frames' time; 0: full resolution
  double speed = 0;                      // fly speed in m/s; 0: from the scene's size
};

// Runs the viewer; returns the exit code (0). `spec` is the frame as the
// command line made it (scene, overrides); `device` gets the swapchain and
// the window system's extensions added.
int run_viewer(FrameSpec spec, DeviceOptions device, const ViewerOptions& options);

}  // namespace shafts
