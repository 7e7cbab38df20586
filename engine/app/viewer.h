// `shafts view SCENE`: the interactive viewer. A GLFW window shows the frame
// the renderer makes (the render graph's RGBA16F image, tonemapped by the
// output pass and blitted into the swapchain), with Dear ImGui controls on
// top: sun altitude and azimuth, shaft method (fp16/fp32) and slices, cloud
// slices, per-pass toggles, exposure, field of view, the frame budget and
// the scale in use, and per-pass GPU milliseconds. README.md, "Viewer", lists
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
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/frame/frame.h"
#include "engine/scene/camera.h"
#include "engine/vk/device.h"

namespace shafts {

struct ViewerOptions {
  uint32_t frames = 0;                   // 0: until the window is closed
  std::filesystem::path screenshot;      // --screenshot: the last frame (.png and .exr)
  std::filesystem::path capture_window;  // --capture-window: the last presented image (PNG)
  std::string script;                    // --script (see parse_view_script)
  std::string glsl_dir;                  // --glsl: hot reload sources; "off"; "": find glsl/
  bool vsync = true;                     // FIFO; off: MAILBOX/IMMEDIATE when offered
  bool show_ui = true;                   // F1 toggles
  bool terrain = true, clouds = true;    // the pass toggles' start (--no-terrain, --no-clouds)
  double scale = 1.0;                    // render resolution / window resolution
  double frame_budget_ms = 100;          // --frame-budget: moving frames' time; 0: full resolution
  double speed = 0;                      // fly speed in m/s; 0: from the scene's size
};

// Scripted input, one entry per frame. A script is a list of steps separated
// by ';' (spaces ignored):
//   KEYS:N        hold KEYS for N frames; KEYS is one or more of w a s d q e
//                 shift ctrl joined by '+' (e.g. w+d:10)
//   wait:N        N frames without input
//   mouse:DX,DY   one frame in which the mouse moved DX, DY pixels with the
//                 look button held (right: turn right; down: look down)
//   sun:ALT,AZ    set the sun's altitude and azimuth in degrees
//   key:NAME      press a key once (F1 toggles the UI, F12 takes a screenshot)
// sun: and key: take no frame of their own: they apply to the next frame
// (the last ones to a frame of their own). Frames past the script get no input.
struct ScriptFrame {
  std::vector<std::string> held;  // w a s d q e shift ctrl
  double mouse_dx = 0, mouse_dy = 0;
  bool set_sun = false;
  double sun_altitude_deg = 0, sun_azimuth_deg = 0;
  std::vector<std::string> pressed;  // F1, F12, ...
};
// Throws std::invalid_argument naming the bad step.
std::vector<ScriptFrame> parse_view_script(const std::string& script);

// Fly camera: yaw from -Z toward +X (the sun azimuth's convention) and pitch
// above the horizontal, both radians.
struct FlyCamera {
  double yaw = 0, pitch = 0;
  static FlyCamera from(const Camera& c);
  // forward from yaw/pitch; up: the world's +Y made orthogonal (no roll).
  void apply(Camera& c) const;
};

// Runs the viewer; returns the exit code (0). `spec` is the frame as the
// command line made it (scene, overrides); `device` gets the swapchain and
// the window system's extensions added.
int run_viewer(FrameSpec spec, DeviceOptions device, const ViewerOptions& options);

}  // namespace shafts
