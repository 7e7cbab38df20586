// The paper's atmosphere (§4, eq. 1-6) on the CPU in double precision: the
// parameters every pass shares, and an independent reference integration
// that the GPU passes are tested against. Its code path is its own (fine
// quadrature, no lookup tables), so it shares no approximation with them.
//
// Frame: metres, +Y up, ground at y = 0, planet centre at (0, -R, 0). A point
// is described by its altitude h (kept apart from its radius R + h, see
// engine/core/numerics.h) and directions by mu, the cosine to the local zenith.
#pragma once
#include <glm/glm.hpp>
#include <limits>

#include "glsl/shared_types.h"

namespace shafts {

// Defaults: Earth, 680/550/440 nm for R, G, B. All overridable by scenes.
struct AtmosphereParams {
  double ground_radius = 6360e3;                                 // m
  double top_radius = 6420e3;                                    // m
  glm::dvec3 rayleigh_scattering{5.802e-6, 13.558e-6, 33.1e-6};  // 1/m at sea level
  double rayleigh_scale_height = 8000.0;                         // m
  double mie_scattering = 3.996e-6;                              // 1/m at sea level
  double mie_extinction = 4.44e-6;                               // 1/m (Mie absorbs)
  double mie_scale_height = 1200.0;                              // m
  double mie_g = 0.8;
  glm::dvec3 sun_irradiance{1.0, 1.0, 1.0};
  double sun_angular_radius = 0.004675;  // rad (0.2678 deg)

  gpu::Atmosphere to_gpu() const;
  bool operator==(const AtmosphereParams&) const = default;
};

// --- Medium (eq. 2-4) -------------------------------------------------------

// Relative densities rho_r, rho_m of air molecules and aerosols (1 at h = 0).
double rayleigh_density(const AtmosphereParams& p, double h);
double mie_density(const AtmosphereParams& p, double h);

// Scattering coefficients k rho (1/m) at altitude h. Rayleigh's goes as
// lambda^-4 (the per-channel k_r); Mie's is grey.
glm::dvec3 rayleigh_scattering_coefficient(const AtmosphereParams& p, double h);
double mie_scattering_coefficient(const AtmosphereParams& p, double h);

// Extinction coefficient (1/m) at altitude h: Rayleigh scattering (air does
// not absorb) plus Mie extinction. Erratum: the paper's eq. 2-3 attenuate
// with the scattering coefficients k_r rho_r + k_m rho_m; aerosols also
// absorb, so the Mie term uses the (larger) extinction coefficient.
glm::dvec3 extinction_coefficient(const AtmosphereParams& p, double h);

// --- Reference integration ----------------------------------------------------

// Resolution of the reference quadrature. Every integral is split into
// segments along the ray (finer where the density is high, graded toward
// where the ray meets or skims the ground, and cut at the edges of the
// Earth's shadow) with an 8-point Gauss-Legendre rule on each;
// refinement splits every segment into that many equal parts, so doubling it
// doubles the number of samples (the convergence tests compare 1 and 2).
struct ReferenceQuadrature {
  int refinement = 1;
};

inline constexpr double kInfiniteDistance = std::numeric_limits<double>::infinity();

// Optical depth (per channel) from altitude h along zenith cosine mu for at
// most max_distance metres, stopping where the ray leaves the top of the
// atmosphere or reaches the ground.
glm::dvec3 optical_depth_along_ray(const AtmosphereParams& p, double h, double mu,
                                   double max_distance = kInfiniteDistance,
                                   ReferenceQuadrature q = {});

// Transmittance from altitude h along mu to the top of the atmosphere; 0 if
// the ray hits the ground.
glm::dvec3 transmittance(const AtmosphereParams& p, double h, double mu,
                         ReferenceQuadrature q = {});

// g_sun of eq. 2: the fraction of sunlight reaching altitude h with the sun
// at zenith cosine mu_s. Includes the visible fraction of the solar disk above
// the local horizon (see atmosphere.cpp for why and how).
glm::dvec3 sun_transmittance(const AtmosphereParams& p, double h, double mu_s,
                             ReferenceQuadrature q = {});

// Eq. 1 with the phase functions factored out: I_s times the integral of
// g_sun * k rho * g_view along the view ray, for Rayleigh and Mie separately.
// Exact to factor out because the scattering angle between the view ray and
// a distant sun is the same at every point of the ray.
struct SkyRadianceComponents {
  glm::dvec3 rayleigh{0.0};
  glm::dvec3 mie{0.0};
};

// Single-scattered light (eq. 1) reaching a camera at altitude h along
// view_dir from its first max_distance metres (the shafts' in-scattering over
// a segment, e.g. up to a terrain hit). Camera at (0, R + h, 0) from the
// planet centre; view_dir and sun_dir are unit vectors in the +Y-up frame.
// The ground is black and nothing beyond it is integrated.
SkyRadianceComponents inscattering_components(const AtmosphereParams& p, double camera_altitude,
                                              const glm::dvec3& view_dir, const glm::dvec3& sun_dir,
                                              double max_distance, ReferenceQuadrature q = {});

// The same to the top of the atmosphere (or the ground).
SkyRadianceComponents sky_radiance_components(const AtmosphereParams& p, double camera_altitude,
                                              const glm::dvec3& view_dir, const glm::dvec3& sun_dir,
                                              ReferenceQuadrature q = {});

// Sky radiance (eq. 1 with the corrected eq. 4):
// F_r(theta) * rayleigh + F_m(theta) * mie, cos(theta) = dot(view_dir, sun_dir).
glm::dvec3 sky_radiance(const AtmosphereParams& p, double camera_altitude,
                        const glm::dvec3& view_dir, const glm::dvec3& sun_dir,
                        ReferenceQuadrature q = {});

// Apply the phase functions to components (what the GPU does per pixel).
glm::dvec3 apply_phase_functions(const AtmosphereParams& p, const SkyRadianceComponents& c,
                                 double cos_theta);

// Closed form of the vertical transmittance from the ground to the top,
// exp(-sum over Rayleigh and Mie of beta H (1 - e^{-h_top / H})), for one
// channel (0 R, 1 G, 2 B): the check on the quadrature.
double vertical_transmittance_closed_form(const AtmosphereParams& p, int channel);

// Altitude above the ground sphere of a world position, without cancellation
// (|p - c|^2 - R^2 formed from the coordinates, c = (0, -R, 0)).
double altitude_of(const glm::dvec3& p, double ground_radius);

}  // namespace shafts
