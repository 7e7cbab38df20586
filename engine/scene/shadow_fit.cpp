#include "engine/scene/shadow_fit.h"

#include <algorithm>
#include <cmath>

namespace shafts {

glm::dmat4 shadow_fit(const FrameSpec& s) {
  if (!s.has_terrain()) return glm::dmat4(1.0);
  const auto& pos = s.scene->terrain->mesh.positions;
  const glm::dvec3 cam = s.camera.position;
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const glm::vec3& p : pos) {
    lo = glm::min(lo, glm::dvec3(p) - cam);
    hi = glm::max(hi, glm::dvec3(p) - cam);
  }
  // Light view: looking along -sun from the camera-relative origin.
  glm::dvec3 l = glm::normalize(s.sun_direction);
  glm::dvec3 helper = std::abs(l.y) < 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  glm::dvec3 x = glm::normalize(glm::cross(helper, l));
  glm::dvec3 y = glm::cross(l, x);
  auto to_light = [&](glm::dvec3 p) {
    return glm::dvec3(glm::dot(p, x), glm::dot(p, y), glm::dot(p, l));
  };
  glm::dvec3 tlo(1e300), thi(-1e300);
  double far = 0;
  for (int i = 0; i < 8; ++i) {
    glm::dvec3 c((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    far = std::max(far, glm::length(c));
    glm::dvec3 t = to_light(c);
    tlo = glm::min(tlo, t);
    thi = glm::max(thi, t);
  }
  // The view frustum up to the farthest terrain corner, in light space.
  if (s.projection == Projection::Perspective) {
    glm::dvec3 f = s.camera.forward, u = s.camera.up, r = glm::normalize(glm::cross(f, u));
    double ty = std::tan(s.camera.yfov * 0.5), tx = ty * double(s.width) / double(s.height);
    glm::dvec3 flo = to_light(glm::dvec3(0)), fhi = flo;
    for (int i = 0; i < 4; ++i) {
      glm::dvec3 d = f + r * ((i & 1) ? tx : -tx) + u * ((i & 2) ? ty : -ty);
      glm::dvec3 t = to_light(d * (far / glm::length(d)) * 1.0);
      flo = glm::min(flo, t);
      fhi = glm::max(fhi, t);
      // Points along the edge nearer than `far` are inside the box already.
    }
    tlo.x = std::max(tlo.x, flo.x);
    tlo.y = std::max(tlo.y, flo.y);
    thi.x = std::min(thi.x, fhi.x);
    thi.y = std::min(thi.y, fhi.y);
    if (!(tlo.x < thi.x && tlo.y < thi.y)) {  // terrain not in view: any valid box
      tlo.x = tlo.y = -1;
      thi.x = thi.y = 1;
    }
  }
  // Orthographic: light x/y -> [-1, 1], depth 0 at the sun side (largest dot with l).
  glm::dmat4 m(1.0);
  for (int k = 0; k < 3; ++k) {
    m[k][0] = x[k];
    m[k][1] = y[k];
    m[k][2] = l[k];
  }
  glm::dmat4 ortho(1.0);
  ortho[0][0] = 2.0 / (thi.x - tlo.x);
  ortho[3][0] = -(thi.x + tlo.x) / (thi.x - tlo.x);
  ortho[1][1] = 2.0 / (thi.y - tlo.y);
  ortho[3][1] = -(thi.y + tlo.y) / (thi.y - tlo.y);
  double margin = 1.0;  // metres, so the nearest caster is not clipped
  ortho[2][2] = -1.0 / (thi.z - tlo.z + 2 * margin);
  ortho[3][2] = (thi.z + margin) / (thi.z - tlo.z + 2 * margin);
  return ortho * m;
}

}  // namespace shafts
