// The paper's atmosphere (§4, eq. 1-6) on the CPU in double precision: the
// parameters every pass shares, and an independent reference integration
// that the GPU passes are tested against. Its code path is its own (fine
// quadrature, no lookup tables), so it shares no approximation with them.
#pragma once
#include "glsl/shared_types.h"

#include <glm/glm.hpp>

namespace shafts {

// Defaults: Earth, 680/550/440 nm for R, G, B. All overridable by scenes.
struct AtmosphereParams {
  double ground_radius = 6360e3;  // m
  double top_radius = 6420e3;     // m
  glm::dvec3 rayleigh_scattering{5.802e-6, 13.558e-6, 33.1e-6};  // 1/m at sea level
  double rayleigh_scale_height = 8000.0;                          // m
  double mie_scattering = 3.996e-6;                               // 1/m at sea level
  double mie_extinction = 4.44e-6;                                // 1/m (Mie absorbs)
  double mie_scale_height = 1200.0;                               // m
  double mie_g = 0.8;
  glm::dvec3 sun_irradiance{1.0, 1.0, 1.0};
  double sun_angular_radius = 0.004675;  // rad (0.2678 deg)

  gpu::Atmosphere to_gpu() const;
};

}  // namespace shafts
