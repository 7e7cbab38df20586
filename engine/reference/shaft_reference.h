// CPU references for the shafts of light (paper §5, eq. 7), independent of
// the slice methods and of the GPU ray march:
//
// - the exact part of a ray that lies in the shadow of a box occluder (the box
//   swept away from the sun), found by clipping in the (t, s) plane;
// - the closed form of the in-scattering missing along that part in a
//   constant-density medium over flat ground, where both transmittances are
//   exponentials in t (the analytic case);
// - the analytic scene itself: flat ground, one tall thin opaque wall, a
//   constant-density atmosphere (huge scale heights and planet radius).
//
// Frame: metres, +Y up, ground at y = 0 (README conventions).
#pragma once
#include <glm/glm.hpp>
#include <optional>

#include "engine/core/atmosphere.h"
#include "engine/scene/scene.h"

namespace shafts {

struct Aabb {
  glm::dvec3 lo{0.0}, hi{0.0};
  bool contains(const glm::dvec3& p) const {
    return glm::all(glm::greaterThanEqual(p, lo)) && glm::all(glm::lessThanEqual(p, hi));
  }
};

struct Interval {
  double a = 0.0, b = 0.0;
};

// The t in [t_min, t_max] for which origin + t dir is in the shadow of `box`
// for a distant sun in direction `sun` (toward the sun; any length, so that
// the box may be given in another affine frame): there is an s >= 0
// with origin + t dir + s sun in the box. The set is an interval (the box
// swept along -sun is convex); nothing when it is empty.
std::optional<Interval> swept_box_interval(const Aabb& box, const glm::dvec3& sun,
                                           const glm::dvec3& origin, const glm::dvec3& dir,
                                           double t_min, double t_max);

// Distance along the ray to where it enters the box (0 when it starts inside);
// nothing when it misses.
std::optional<double> ray_box_entry(const Aabb& box, const glm::dvec3& origin,
                                    const glm::dvec3& dir);

// A homogeneous medium over flat ground, up to the altitude `top`: the
// analytic case. Coefficients per metre, per channel.
struct ConstantMedium {
  glm::dvec3 rayleigh_scattering{0.0};
  double mie_scattering = 0.0;
  glm::dvec3 extinction{0.0};  // Rayleigh scattering + Mie extinction
  double mie_g = 0.0;
  double top = 0.0;  // y of the top of the medium (m)
  glm::dvec3 irradiance{1.0};
};

// The medium an AtmosphereParams describes when its density is 1 everywhere
// (scale heights >> the scene) and its ground is flat (radius >> the scene).
ConstantMedium constant_medium(const AtmosphereParams& p);

// Closed form of \int_a^b E sigma_s(theta) T_view(t) T_sun(t) dt along the ray
// origin + t dir (dir unit), with T_view = exp(-beta t) and T_sun the
// transmittance from the point to the top of the medium toward the sun,
// exp(-beta (top - y(t)) / sun.y): the in-scattering that a shadow over
// [a, b] removes. sigma_s(theta) = k_r F_r(theta) + k_m F_m(theta).
glm::dvec3 constant_medium_inscatter(const ConstantMedium& m, const glm::dvec3& origin,
                                     const glm::dvec3& dir, const glm::dvec3& sun, double a,
                                     double b);

// --- The analytic scene --------------------------------------------------------

struct WallSceneParams {
  double ground_half_x = 6000.0, ground_min_z = -9000.0, ground_max_z = 2000.0;  // ground quad
  Aabb wall{{-4000.0, 0.0, -3010.0}, {4000.0, 1200.0, -2990.0}};                 // opaque box
  glm::dvec3 camera{0.0, 400.0, 0.0};
  double camera_pitch_deg = -25.0;  // looking along -Z, tilted down
  double yfov_deg = 36.0;
  double sun_altitude_deg = 30.0, sun_azimuth_deg = 0.0;  // azimuth 0: toward -Z, behind the wall
  double planet_radius = 1e8;                             // m: flat to 0.5 m over 10 km
  double scale_height = 1e9;                              // m: density 1 - 1e-5 at the top
  double medium_top = 8000.0;                             // m above the ground
};

// Flat ground (one quad at y = 0) plus the wall as a closed box, both in one
// triangle mesh (no heightmap); the Earth's coefficients with constant density.
Scene make_wall_scene(const WallSceneParams& w);

// The in-scattering missing from the ray origin + t dir because of the wall:
// the closed form over the part of the ray in the wall's shadow, before the
// ray ends on the ground or the wall. Zero when the ray misses the shadow.
glm::dvec3 wall_missing_inscatter(const WallSceneParams& w, const AtmosphereParams& atmosphere,
                                  const glm::dvec3& origin, const glm::dvec3& dir,
                                  const glm::dvec3& sun);

// Where the ray ends in the wall scene (ground plane or wall); nothing when it
// goes up forever.
std::optional<double> wall_scene_hit(const WallSceneParams& w, const glm::dvec3& origin,
                                     const glm::dvec3& dir);

}  // namespace shafts
