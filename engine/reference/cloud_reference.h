// The cloud model of paper §4.2 (passes/clouds.h) integrated along single
// view rays in double precision: the independent reference the GPU's slices
// are tested against. It shares no approximation with them: no slices, no
// attenuation buffer, no per-vertex interpolation, no g_sun table. The air's
// g_sun (eq. 2), g_view (eq. 3) and in-scattering (eq. 1) come from the
// reference atmosphere (engine/core/atmosphere.h).
//
// The model. Along a view ray from the camera, with the cloud's extinction
// sigma(t) (1/m, CloudVolume::density, zero outside the box), what the eye
// sees is
//   L = T_c(D) B + int_0^D T_c(t) sigma(t) [ g_view(t) I_s g_sun(p) (F(theta) G(p) + a/(4 pi))
//                                            + I_air(0, t) ] dt
// where
//   B        the cloud-free radiance of the pixel (sky or terrain, with all of
//            its air), D its distance;
//   T_c(t)   = exp(-int_0^t sigma), the cloud's transmittance from the camera;
//   G(p)     = exp(-int_0^inf sigma(p + u l) du), the cloud's transmittance
//            toward the sun: the paper's G_p;
//   F        Cornette-Shanks (eq. 6) with the atmosphere's Mie g, theta the
//            angle between the view ray and the sun; the single-scattering
//            albedo of cloud droplets is taken as 1;
//   a        the constant ambient term for multiple scattering (paper §7): the
//            fraction of the sunlight reaching the point that is scattered
//            again, isotropically and unshadowed;
//   I_air(0, t)  the air's single scattering between the camera and t without
//            shadows (eq. 1 with the corrected eq. 4): B holds the whole
//            ray's, and the cloud hides what lies behind it; the integral
//            restores the haze in front of the cloud exactly, since
//            int (T_c(t) - T_c(D)) dI_air(t) = int T_c sigma I_air(0, t) dt.
// Shadows of the clouds on the air (shafts) are not part of it (the paper's
// step 5 subtracts them); on the terrain, cloud_reference_sunlight_at says how
// much sun reaches a ground point.
//
// Quadrature: midpoint rule on segments of at most `step` metres along the
// view ray and toward the sun, with each segment's transmittance integrated
// exactly for constant coefficients; halving `step` is the convergence check.
#pragma once
#include <functional>
#include <glm/glm.hpp>

#include "engine/core/atmosphere.h"
#include "engine/scene/volume.h"

namespace shafts {

struct CloudMedium {
  glm::dmat4 unit_cube_to_world{1.0};  // the box
  // Extinction (1/m) at a point of the unit cube; only called inside it.
  std::function<double(const glm::dvec3& unit)> density;
  double step = 10.0;  // longest quadrature segment (m)
};

// The volume's trilinear density (CloudVolume::density_at_unit), with a step
// of the smallest world-space voxel edge over steps_per_voxel.
CloudMedium cloud_medium(const CloudVolume& volume, double steps_per_voxel = 4.0);

struct CloudLight {
  AtmosphereParams atmosphere;        // I_s, the Mie g, and the air
  glm::dvec3 sun_direction{0, 1, 0};  // unit, toward the sun
  double ambient = 1.0;               // a
};

struct CloudRay {
  glm::dvec3 radiance{0.0};    // what the cloud adds (linear, not pre-exposed)
  double transmittance = 1.0;  // T_c(D): multiplies the cloud-free radiance
  bool hits_box = false;       // the ray meets the box before max_distance
};

// One view ray from world position `camera` along unit `dir`, up to
// max_distance (the terrain's distance, or infinity).
CloudRay cloud_reference_ray(const CloudMedium& medium, const CloudLight& light,
                             const glm::dvec3& camera, const glm::dvec3& dir,
                             double max_distance = kInfiniteDistance);

// G_p at a world point: the cloud's transmittance toward the sun (1 outside
// the box's shadow).
double cloud_reference_transmittance_to_sun(const CloudMedium& medium, const glm::dvec3& point,
                                            const glm::dvec3& sun_direction);

// The direct sunlight reaching a ground (or any) world point under the
// clouds: the irradiance on a plane facing the sun, I_s g_sun(p) G(p), with
// g_sun the air's transmittance toward the sun (eq. 2, the reference
// atmosphere) and G(p) the cloud's. A Lambertian surface of albedo rho and
// normal n there reflects rho / pi max(n.l, 0) times it (the terrain's lit
// term, glsl/terrain.frag); the ambient skylight is not shadowed by clouds.
glm::dvec3 cloud_reference_sunlight_at(const CloudMedium& medium, const CloudLight& light,
                                       const glm::dvec3& point);

// The parameters [t0, t1] where the ray p + t dir lies inside the box,
// clipped to t >= 0; false if it misses.
bool cloud_box_interval(const glm::dmat4& unit_cube_to_world, const glm::dvec3& p,
                        const glm::dvec3& dir, double& t0, double& t1);

}  // namespace shafts
