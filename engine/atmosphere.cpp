#include "engine/atmosphere.h"

namespace shafts {

gpu::Atmosphere AtmosphereParams::to_gpu() const {
  gpu::Atmosphere a{};
  a.radii = {float(ground_radius), float(top_radius), float(rayleigh_scale_height),
             float(mie_scale_height)};
  a.rayleigh = {float(rayleigh_scattering.x), float(rayleigh_scattering.y),
                float(rayleigh_scattering.z), 0.f};
  a.mie = {float(mie_scattering), float(mie_extinction), float(mie_g), 0.f};
  a.sun = {float(sun_irradiance.x), float(sun_irradiance.y), float(sun_irradiance.z),
           float(sun_angular_radius)};
  return a;
}

}  // namespace shafts
