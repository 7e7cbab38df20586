#include "engine/reference/cloud_reference.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/core/numerics.h"

namespace shafts {
namespace {

// Altitude above the ground sphere (centre (0, -R, 0)) without cancellation.
double altitude(const glm::dvec3& p, double R) {
  const double d2_minus_R2 = p.x * p.x + p.z * p.z + p.y * (2.0 * R + p.y);
  const double d = std::sqrt(p.x * p.x + p.z * p.z + (p.y + R) * (p.y + R));
  return d2_minus_R2 / (d + R);
}

glm::dvec3 zenith(const glm::dvec3& p, double R) { return glm::normalize(p + glm::dvec3(0, R, 0)); }

glm::dvec3 exp_neg(const glm::dvec3& x) { return glm::exp(-x); }

glm::dvec3 mean_transmittance(const glm::dvec3& x) {
  return {one_minus_exp_neg_over_x(x.x), one_minus_exp_neg_over_x(x.y),
          one_minus_exp_neg_over_x(x.z)};
}

double optical_depth(const CloudMedium& m, const glm::dmat4& to_unit, const glm::dvec3& p,
                     const glm::dvec3& dir, double t0, double t1) {
  const double length = t1 - t0;
  if (!(length > 0.0)) return 0.0;
  const int n = std::max(1, int(std::ceil(length / m.step)));
  const double dt = length / n;
  double tau = 0.0;
  for (int i = 0; i < n; ++i) {
    const glm::dvec3 x = p + dir * (t0 + (i + 0.5) * dt);
    const glm::dvec3 u = glm::dvec3(to_unit * glm::dvec4(x, 1.0));
    if (glm::all(glm::greaterThanEqual(u, glm::dvec3(0.0))) &&
        glm::all(glm::lessThanEqual(u, glm::dvec3(1.0))))
      tau += m.density(u) * dt;
  }
  return tau;
}

}  // namespace

bool cloud_box_interval(const glm::dmat4& unit_cube_to_world, const glm::dvec3& p,
                        const glm::dvec3& dir, double& t0, double& t1) {
  const glm::dmat4 inv = glm::inverse(unit_cube_to_world);
  const glm::dvec3 o(inv * glm::dvec4(p, 1.0));
  const glm::dvec3 d(inv * glm::dvec4(dir, 0.0));
  t0 = 0.0;
  t1 = kInfiniteDistance;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (o[k] < 0.0 || o[k] > 1.0) return false;
      continue;
    }
    double a = -o[k] / d[k], b = (1.0 - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t1 > t0;
}

CloudMedium cloud_medium(const CloudVolume& v, double steps_per_voxel) {
  CloudMedium m;
  m.unit_cube_to_world = v.unit_cube_to_world;
  const CloudVolume* vp = &v;
  m.density = [vp](const glm::dvec3& u) { return vp->density_at_unit(u); };
  double edge = kInfiniteDistance;
  for (int k = 0; k < 3; ++k)
    edge = std::min(edge, glm::length(glm::dvec3(v.unit_cube_to_world[k])) / double(v.dims[k]));
  m.step = edge / steps_per_voxel;
  return m;
}

double cloud_reference_transmittance_to_sun(const CloudMedium& m, const glm::dvec3& point,
                                            const glm::dvec3& sun) {
  double t0, t1;
  const glm::dvec3 l = glm::normalize(sun);
  if (!cloud_box_interval(m.unit_cube_to_world, point, l, t0, t1)) return 1.0;
  return std::exp(-optical_depth(m, glm::inverse(m.unit_cube_to_world), point, l, t0, t1));
}

glm::dvec3 cloud_reference_sunlight_at(const CloudMedium& m, const CloudLight& light,
                                       const glm::dvec3& point) {
  const AtmosphereParams& a = light.atmosphere;
  const glm::dvec3 l = glm::normalize(light.sun_direction);
  const double R = a.ground_radius;
  const glm::dvec3 g_sun =
      sun_transmittance(a, std::max(altitude(point, R), 0.0), glm::dot(l, zenith(point, R)));
  return a.sun_irradiance * g_sun * cloud_reference_transmittance_to_sun(m, point, l);
}

CloudRay cloud_reference_ray(const CloudMedium& m, const CloudLight& light,
                             const glm::dvec3& camera, const glm::dvec3& dir_in,
                             double max_distance) {
  CloudRay r;
  const glm::dvec3 dir = glm::normalize(dir_in);
  double t0, t1;
  if (!cloud_box_interval(m.unit_cube_to_world, camera, dir, t0, t1)) return r;
  t1 = std::min(t1, max_distance);
  if (!(t1 > t0)) return r;
  r.hits_box = true;

  const AtmosphereParams& a = light.atmosphere;
  const double R = a.ground_radius;
  const glm::dvec3 l = glm::normalize(light.sun_direction);
  const double cos_theta = glm::dot(dir, l);
  const double mie_phase = cornette_shanks_phase(cos_theta, a.mie_g);
  const double rayleigh = rayleigh_phase(cos_theta);
  const double ambient = light.ambient / (4.0 * std::numbers::pi);
  const glm::dmat4 to_unit = glm::inverse(m.unit_cube_to_world);

  // The air from the camera to the box: its transmittance and in-scattering
  // (engine/core/atmosphere.h places the camera above the pole; only angles to the
  // local zenith and to the sun matter, so express both in a zenith frame).
  const double h_cam = altitude(camera, R);
  const glm::dvec3 up = zenith(camera, R);
  const glm::dvec3 e1 = glm::normalize(
      glm::cross(up, std::abs(up.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1)));
  const glm::dvec3 e3 = glm::cross(e1, up);
  auto local = [&](const glm::dvec3& v) {
    return glm::dvec3(glm::dot(v, e1), glm::dot(v, up), glm::dot(v, e3));
  };
  glm::dvec3 tau_air = optical_depth_along_ray(a, h_cam, glm::dot(dir, up), t0);
  glm::dvec3 haze(0.0);  // I_air(0, t)
  if (t0 > 0.0)
    haze = apply_phase_functions(a, inscattering_components(a, h_cam, local(dir), local(l), t0),
                                 cos_theta);

  glm::dvec3 t_air = exp_neg(tau_air);
  double t_cloud = 1.0;
  const int n = std::max(1, int(std::ceil((t1 - t0) / m.step)));
  const double dt = (t1 - t0) / n;
  for (int i = 0; i < n; ++i) {
    const glm::dvec3 p = camera + dir * (t0 + (i + 0.5) * dt);
    const glm::dvec3 u = glm::dvec3(to_unit * glm::dvec4(p, 1.0));
    const double sigma = std::max(0.0, m.density(glm::clamp(u, 0.0, 1.0)));
    const double h = altitude(p, R);
    const glm::dvec3 g_sun = sun_transmittance(a, h, glm::dot(l, zenith(p, R)));
    const glm::dvec3 sunlight = a.sun_irradiance * g_sun;
    const glm::dvec3 x_air = extinction_coefficient(a, h) * dt;
    const double x_cloud = sigma * dt;
    // The air's own in-scattering over the segment (no cloud shadow).
    const glm::dvec3 d_haze = t_air * sunlight *
                              (rayleigh * rayleigh_scattering_coefficient(a, h) +
                               mie_phase * mie_scattering_coefficient(a, h)) *
                              dt * mean_transmittance(x_air);
    if (sigma > 0.0) {
      const double G = cloud_reference_transmittance_to_sun(m, p, l);
      const glm::dvec3 source = sunlight * (mie_phase * G + ambient);
      r.radiance += t_cloud * t_air * source * x_cloud * mean_transmittance(x_air + x_cloud);
      r.radiance += t_cloud * (haze + 0.5 * d_haze) * x_cloud * one_minus_exp_neg_over_x(x_cloud);
    }
    haze += d_haze;
    t_air *= exp_neg(x_air);
    t_cloud *= std::exp(-x_cloud);
  }
  r.transmittance = t_cloud;
  return r;
}

}  // namespace shafts
