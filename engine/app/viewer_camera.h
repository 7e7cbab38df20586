// The viewer's fly camera: WASD/QE moves, the mouse turns (engine/app/README.md, "The viewer").
#pragma once
#include "engine/scene/camera.h"
#include "engine/scene/frame_spec.h"

namespace shafts {

// Fly camera: yaw from -Z toward +X (the sun azimuth's convention) and pitch
// above the horizontal, both radians.
struct FlyCamera {
  double yaw = 0, pitch = 0;
  static FlyCamera from(const Camera& c);
  // forward from yaw/pitch; up: the world's +Y made orthogonal (no roll).
  void apply(Camera& c) const;
};

// The held keys and mouse motion of one frame, from the window or the script.
struct FlyInput {
  bool forward = false, back = false, left = false, right = false, down = false, up = false;
  bool fast = false, slow = false;
  double look_dx = 0, look_dy = 0;  // pixels
};

// Turns `fly` by the mouse motion (pitch kept within 89 degrees of the
// horizontal) and moves `camera` by the keys at `speed` m/s (shift 5x, ctrl
// 1/5) for `dt` seconds.
void fly(const FlyInput& in, double speed, double dt, FlyCamera& fly, Camera& camera);

// The fly speed in m/s that crosses the scene's terrain in about 20 s (50
// without terrain).
double default_fly_speed(const FrameSpec& spec);

}  // namespace shafts
