// The small cloud scenes the cloud tests share (tests/clouds_test.cpp on the
// GPU, passes/cloud_slicing_test.cpp on the CPU): a three-lobed blob and the
// views of it with the sun ahead, behind and to the side.
#pragma once
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "engine/scene/frame_spec.h"
#include "engine/scene/scene.h"
#include "engine/scene/volume.h"

namespace shafts::test {

constexpr uint32_t kWidth = 96, kHeight = 72;

// A small cloud: three smooth lobes on a 24 x 12 x 24 grid, 2.4 x 1.2 x 2.4 km
// at 1.4-2.6 km, peak extinction ~0.012/m (optical depth ~10 through it).
inline CloudVolume blob_volume(double scale) {
  CloudVolume v;
  v.dims = {24, 12, 24};
  v.density_scale = scale;
  v.density.resize(v.voxel_count());
  const glm::dvec3 lobes[3] = {{0.5, 0.45, 0.5}, {0.3, 0.55, 0.4}, {0.68, 0.5, 0.62}};
  const double radii[3] = {0.28, 0.2, 0.18};
  for (uint32_t z = 0; z < v.dims.z; ++z)
    for (uint32_t y = 0; y < v.dims.y; ++y)
      for (uint32_t x = 0; x < v.dims.x; ++x) {
        glm::dvec3 q = (glm::dvec3(x, y, z) + 0.5) / glm::dvec3(v.dims);
        double f = -0.35;
        for (int i = 0; i < 3; ++i) {
          glm::dvec3 e = (q - lobes[i]) / glm::dvec3(radii[i], radii[i] * 0.9, radii[i]);
          f += std::exp(-glm::dot(e, e));
        }
        v.density[(size_t(z) * v.dims.y + y) * v.dims.x + x] =
            float(std::max(0.0, f) * 0.02 * scale);
      }
  v.unit_cube_to_world = glm::dmat4(1.0);
  v.unit_cube_to_world[0][0] = 2400;
  v.unit_cube_to_world[1][1] = 1200;
  v.unit_cube_to_world[2][2] = 2400;
  v.unit_cube_to_world[3] = glm::dvec4(-1200, 1400, -6200, 1);
  return v;
}

// These tests are of steps 4a/4b alone, against a reference without the
// shafts (step 5): frames are made without the shafts pass.
inline void clouds_only(FrameSpec& s) { s.shaft_method = ShaftMethod::None; }

inline std::shared_ptr<const Scene> scene_with(std::optional<CloudVolume> clouds) {
  auto s = std::make_shared<Scene>();
  s->name = "cloud-test";
  s->clouds = std::move(clouds);
  return s;
}

struct View {
  const char* name;
  glm::dvec3 camera;
  double sun_altitude_deg, sun_azimuth_deg;  // NaN azimuth: the sun along +-forward
  int along_forward = 0;                     // +1 exactly ahead, -1 exactly behind
};

inline FrameSpec spec_for(const View& view, std::shared_ptr<const Scene> scene, uint32_t slices) {
  FrameSpec s;
  s.width = kWidth;
  s.height = kHeight;
  s.camera = camera_looking_at(view.camera, {0, 2000, -5000}, 40 * std::numbers::pi / 180.0);
  s.camera.znear = 1.0;
  if (view.along_forward != 0)
    s.sun_direction = double(view.along_forward) * s.camera.forward;
  else
    s.sun_direction = sun_direction(view.sun_altitude_deg * std::numbers::pi / 180.0,
                                    view.sun_azimuth_deg * std::numbers::pi / 180.0);
  s.scene = std::move(scene);
  s.cloud_slices = slices;
  s.cloud_ambient = 0.8;
  clouds_only(s);
  return s;
}

}  // namespace shafts::test
