// The viewer and the sun, in the project's world frame: metres, +Y up,
// ground at y = 0, the default camera looks along -Z.
//
// Sun angles: altitude alpha above the horizon, azimuth phi measured from -Z
// toward +X, so the direction TO the sun is
//   (cos alpha sin phi, sin alpha, -cos alpha cos phi).
// At phi = 0 the sun stands straight ahead of a default camera.
#pragma once
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <limits>
#include <optional>

namespace shafts {

struct Camera {
  glm::dvec3 position{0.0};
  glm::dvec3 forward{0.0, 0.0, -1.0};                     // unit
  glm::dvec3 up{0.0, 1.0, 0.0};                           // unit, orthogonal to forward
  double yfov = 0.785398163397448;                        // vertical field of view, rad
  double znear = 0.1;                                     // m
  double zfar = std::numeric_limits<double>::infinity();  // m; infinite when glTF gives none
  std::optional<double> aspect_ratio;  // width / height, when the scene fixes one
  bool operator==(const Camera&) const = default;
};

// The sun as a scene states it. Its irradiance is the atmosphere's
// sun_irradiance; the scene loader has already multiplied color x intensity
// into Scene::atmosphere.sun_irradiance, so these are kept for reference only.
struct Sun {
  glm::dvec3 direction{0.0, 1.0, 0.0};  // unit, from the ground TO the sun
  glm::dvec3 color{1.0};
  double intensity = 1.0;
};

struct SunAngles {
  double altitude = 0.0;  // rad, -pi/2 .. pi/2
  double azimuth = 0.0;   // rad, -pi .. pi; 0 when the sun is at the zenith or nadir
};

glm::dvec3 sun_direction(double altitude_rad, double azimuth_rad);
// The inverse of sun_direction; `direction` need not be unit length.
SunAngles sun_angles(glm::dvec3 direction);

glm::dvec3 camera_right(const Camera& camera);  // forward x up
// World to view: right-handed, the camera looks along its -Z, up is +Y.
glm::dmat4 view_matrix(const Camera& camera);
// A camera at `position` looking at `target`; `up_hint` need only not be
// parallel to the view direction.
Camera camera_looking_at(glm::dvec3 position, glm::dvec3 target, double yfov,
                         glm::dvec3 up_hint = {0.0, 1.0, 0.0});

// glTF node rotations: a glTF camera looks along its local -Z with +Y up, and
// a directional light shines along its local -Z, so its +Z points TO the sun.
glm::dquat camera_node_rotation(const Camera& camera);
glm::dquat sun_node_rotation(glm::dvec3 direction_to_sun);

}  // namespace shafts
