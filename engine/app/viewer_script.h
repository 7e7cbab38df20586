// The script a scripted viewer run (--script; tests, batch screenshots) is
// driven by: the fly camera's keys and mouse and the settings, frame by frame.
#pragma once
#include <string>
#include <vector>

#include "engine/app/viewer_camera.h"

namespace shafts {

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

// The frame's held keys and mouse motion added to the window's.
void add_script_input(const ScriptFrame& f, FlyInput& in);

}  // namespace shafts
