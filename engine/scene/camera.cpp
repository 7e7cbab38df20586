#include "engine/scene/camera.h"

#include <cmath>

namespace shafts {

glm::dvec3 sun_direction(double altitude_rad, double azimuth_rad) {
  double c = std::cos(altitude_rad);
  return {c * std::sin(azimuth_rad), std::sin(altitude_rad), -c * std::cos(azimuth_rad)};
}

SunAngles sun_angles(glm::dvec3 direction) {
  glm::dvec3 d = glm::normalize(direction);
  double horizontal = std::hypot(d.x, d.z);
  SunAngles a;
  // atan2 of the vertical against the horizontal part stays accurate near
  // the zenith, where asin(d.y) would lose digits.
  a.altitude = std::atan2(d.y, horizontal);
  a.azimuth = horizontal > 0.0 ? std::atan2(d.x, -d.z) : 0.0;
  return a;
}

glm::dvec3 camera_right(const Camera& camera) { return glm::cross(camera.forward, camera.up); }

glm::dmat4 view_matrix(const Camera& camera) {
  glm::dvec3 r = camera_right(camera);
  glm::dvec3 u = camera.up;
  glm::dvec3 b = -camera.forward;  // view +Z points backwards
  glm::dmat4 m(1.0);
  for (int i = 0; i < 3; ++i) {
    m[i][0] = r[i];
    m[i][1] = u[i];
    m[i][2] = b[i];
  }
  m[3][0] = -glm::dot(r, camera.position);
  m[3][1] = -glm::dot(u, camera.position);
  m[3][2] = -glm::dot(b, camera.position);
  return m;
}

Camera camera_looking_at(glm::dvec3 position, glm::dvec3 target, double yfov, glm::dvec3 up_hint) {
  Camera c;
  c.position = position;
  c.forward = glm::normalize(target - position);
  c.up = glm::normalize(up_hint - glm::dot(up_hint, c.forward) * c.forward);
  c.yfov = yfov;
  return c;
}

glm::dquat camera_node_rotation(const Camera& camera) {
  // Columns are where the node's local +X, +Y, +Z go.
  glm::dmat3 basis(camera_right(camera), camera.up, -camera.forward);
  return glm::normalize(glm::quat_cast(basis));
}

glm::dquat sun_node_rotation(glm::dvec3 direction_to_sun) {
  glm::dvec3 z = glm::normalize(direction_to_sun);
  // Any +Y orthogonal to +Z will do; take the one nearest world up so the
  // light's frame is well defined except at the zenith.
  glm::dvec3 hint = std::abs(z.y) < 0.999 ? glm::dvec3(0.0, 1.0, 0.0) : glm::dvec3(0.0, 0.0, -1.0);
  glm::dvec3 x = glm::normalize(glm::cross(hint, z));
  glm::dvec3 y = glm::cross(z, x);
  return glm::normalize(glm::quat_cast(glm::dmat3(x, y, z)));
}

}  // namespace shafts
