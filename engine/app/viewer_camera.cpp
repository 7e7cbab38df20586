#include "engine/app/viewer_camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/scene/scene.h"

namespace shafts {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kMouseRadiansPerPixel = 0.1 * kDeg;

}  // namespace

FlyCamera FlyCamera::from(const Camera& c) {
  FlyCamera f;
  f.yaw = std::atan2(c.forward.x, -c.forward.z);
  f.pitch = std::asin(std::clamp(c.forward.y, -1.0, 1.0));
  return f;
}

void FlyCamera::apply(Camera& c) const {
  double cp = std::cos(pitch);
  c.forward = {cp * std::sin(yaw), std::sin(pitch), -cp * std::cos(yaw)};
  glm::dvec3 world_up(0, 1, 0);
  c.up = glm::normalize(world_up - glm::dot(world_up, c.forward) * c.forward);
}

void fly(const FlyInput& in, double speed, double dt, FlyCamera& fly, Camera& camera) {
  if (in.look_dx != 0 || in.look_dy != 0) {
    fly.yaw += in.look_dx * kMouseRadiansPerPixel;
    fly.pitch =
        std::clamp(fly.pitch - in.look_dy * kMouseRadiansPerPixel, -89.0 * kDeg, 89.0 * kDeg);
    fly.apply(camera);
  }
  glm::dvec3 move(0);
  glm::dvec3 right = camera_right(camera);
  if (in.forward) move += camera.forward;
  if (in.back) move -= camera.forward;
  if (in.right) move += right;
  if (in.left) move -= right;
  if (in.up) move += glm::dvec3(0, 1, 0);
  if (in.down) move -= glm::dvec3(0, 1, 0);
  if (glm::length(move) > 0) {
    double v = speed * (in.fast ? 5.0 : 1.0) * (in.slow ? 0.2 : 1.0);
    camera.position += glm::normalize(move) * (v * dt);
  }
}

double default_fly_speed(const FrameSpec& spec) {
  if (!spec.has_terrain()) return 50;
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : spec.scene->terrain->mesh.positions) {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  return std::clamp(glm::length(hi - lo) / 20.0, 1.0, 10000.0);
}

}  // namespace shafts
