#include "passes/cloud_slicing.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace shafts {

CloudBox occupied_unit_box(const CloudVolume& v) {
  glm::uvec3 lo(UINT32_MAX), hi(0);
  bool any = false;
  for (uint32_t z = 0; z < v.dims.z; ++z)
    for (uint32_t y = 0; y < v.dims.y; ++y) {
      const float* row = &v.density[(size_t(z) * v.dims.y + y) * v.dims.x];
      for (uint32_t x = 0; x < v.dims.x; ++x)
        if (row[x] > 0.f) {
          lo = glm::min(lo, glm::uvec3(x, y, z));
          hi = glm::max(hi, glm::uvec3(x, y, z));
          any = true;
        }
    }
  // Empty: the whole cube (nothing will be drawn, but the slicing stays
  // well defined).
  if (!any) return {glm::dvec3(0.0), glm::dvec3(1.0)};
  // Trilinear filtering spreads voxel i over one voxel either side of its
  // centre (i + 0.5) / n: (i - 0.5) / n .. (i + 1.5) / n.
  const glm::dvec3 n(v.dims);
  return {glm::clamp((glm::dvec3(lo) - 0.5) / n, 0.0, 1.0),
          glm::clamp((glm::dvec3(hi) + 1.5) / n, 0.0, 1.0)};
}

glm::dmat4 cloud_box_to_world(const CloudVolume& v) {
  const CloudBox b = occupied_unit_box(v);
  glm::dmat4 m(1.0);
  for (int k = 0; k < 3; ++k) m[k][k] = b.hi[k] - b.lo[k];
  m[3] = glm::dvec4(b.lo, 1.0);
  return v.unit_cube_to_world * m;
}

std::array<glm::dvec3, 8> cloud_box_world(const CloudVolume& v) {
  const glm::dmat4 m = cloud_box_to_world(v);
  std::array<glm::dvec3, 8> c;
  for (int i = 0; i < 8; ++i) {
    glm::dvec4 p = m * glm::dvec4(i & 1, (i >> 1) & 1, (i >> 2) & 1, 1.0);
    c[i] = glm::dvec3(p) / p.w;
  }
  return c;
}

glm::dmat4 camera_shift(const FrameSpec& spec) {
  glm::dmat4 shift(1.0);
  shift[3] = glm::dvec4(-spec.camera.position, 1.0);
  return shift;
}

std::array<glm::dvec3, 8> cloud_box_rel(const FrameSpec& spec) {
  std::array<glm::dvec3, 8> c = cloud_box_world(*spec.scene->clouds);
  for (auto& p : c) p -= spec.camera.position;
  return c;
}

CloudSlicing cloud_slicing(const FrameSpec& spec) {
  CloudSlicing r;
  if (!spec.has_clouds()) return r;
  const glm::dvec3 l = glm::normalize(spec.sun_direction);
  // A fisheye looks at the upward hemisphere whatever the camera's
  // orientation: its slicing serves only the attenuation buffer, and the
  // zenith stands for the view.
  const glm::dvec3 v = spec.projection == Projection::Fisheye ? glm::dvec3(0.0, 1.0, 0.0)
                                                              : glm::normalize(spec.camera.forward);
  // Half-angle slicing (passes/clouds.h): with the sun ahead, l + v (back to
  // front); behind, l - v (front to back). |l +- v| >= sqrt(2) in its case.
  r.back_to_front = glm::dot(l, v) >= 0.0;
  r.normal = glm::normalize(r.back_to_front ? l + v : l - v);
  const auto corners = cloud_box_rel(spec);
  double d_min = 1e300, d_max = -1e300;
  for (const glm::dvec3& c : corners) {
    d_min = std::min(d_min, glm::dot(c, r.normal));
    d_max = std::max(d_max, glm::dot(c, r.normal));
  }
  // At least 2 slices: the attenuation buffer is a 2D array image (one layer
  // would make its view a plain 2D one).
  r.count = std::max(2u, spec.cloud_slices);
  r.d_max = d_max;
  r.spacing = (d_max - d_min) / double(r.count);
  r.light_path = r.spacing / glm::dot(l, r.normal);

  // The sun's orthographic view fitted to the box: x along the box's x edge
  // as seen from the sun (its z edge when x points at the sun), so a box
  // with a vertical axis fills the square well; y completes the basis.
  glm::dvec3 e = glm::dvec3(spec.scene->clouds->unit_cube_to_world[0]);
  glm::dvec3 ex = e - l * glm::dot(e, l);
  if (glm::length(ex) < 1e-6 * glm::length(e)) {
    e = glm::dvec3(spec.scene->clouds->unit_cube_to_world[2]);
    ex = e - l * glm::dot(e, l);
  }
  const glm::dvec3 x = glm::normalize(ex);
  const glm::dvec3 y = glm::cross(l, x);
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const glm::dvec3& c : corners) {
    glm::dvec2 q(glm::dot(c, x), glm::dot(c, y));
    lo = glm::min(lo, q);
    hi = glm::max(hi, q);
  }
  const glm::dvec2 size = hi - lo;
  glm::dmat4 m(0.0);
  for (int k = 0; k < 3; ++k) {
    m[k][0] = x[k] / size.x;
    m[k][1] = y[k] / size.y;
    m[k][2] = l[k];
  }
  m[3] = glm::dvec4(-lo.x / size.x, -lo.y / size.y, 0.0, 1.0);
  r.sun_view = m;
  return r;
}

std::array<uint32_t, 4> cloud_screen_rect(const FrameSpec& spec) {
  const std::array<uint32_t, 4> full = {0, 0, spec.width, spec.height};
  if (!spec.has_clouds() || spec.projection == Projection::Fisheye) return full;
  const glm::dmat4 vp = view_projection(spec);
  const double n = spec.camera.znear > 0 ? spec.camera.znear : 0.1;
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const glm::dvec3& c : cloud_box_rel(spec)) {
    glm::dvec4 clip = vp * glm::dvec4(c, 1.0);
    if (!(clip.w > n)) return full;  // a corner at or behind the near plane
    glm::dvec2 ndc = glm::dvec2(clip) / clip.w;
    lo = glm::min(lo, ndc);
    hi = glm::max(hi, ndc);
  }
  // NDC -> pixels, widened by a pixel for rasterization at the edges.
  auto px = [](double ndc, uint32_t size) {
    return std::clamp((ndc * 0.5 + 0.5) * double(size), 0.0, double(size));
  };
  const double x0 = std::floor(px(lo.x, spec.width)) - 1,
               y0 = std::floor(px(lo.y, spec.height)) - 1;
  const double x1 = std::ceil(px(hi.x, spec.width)) + 1, y1 = std::ceil(px(hi.y, spec.height)) + 1;
  const uint32_t ax = uint32_t(std::max(x0, 0.0)), ay = uint32_t(std::max(y0, 0.0));
  const uint32_t bx = uint32_t(std::min(x1, double(spec.width)));
  const uint32_t by = uint32_t(std::min(y1, double(spec.height)));
  if (bx <= ax || by <= ay) return {0, 0, 0, 0};
  return {ax, ay, bx - ax, by - ay};
}

}  // namespace shafts
