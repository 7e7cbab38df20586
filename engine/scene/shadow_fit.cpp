#include "engine/scene/shadow_fit.h"

#include <algorithm>
#include <cmath>

#include "engine/scene/scene.h"

namespace shafts {

// The whole terrain's box, not the part in view: texels are larger than the
// camera-clipped fit's, measured (2048^2) valley and noon from their cameras
// 16.9 -> 19.5 m across the sun's view (noon 13.1 -> 19.4 m along it),
// cumulus 17.3 -> 17.5 m, and the straight-down view of
// tests/terrain_test.cpp 11.4 -> 14.9 m; its agreement with the exact ray
// test is unchanged (99.934% -> 99.933% at 2048^2, 99.863% -> 99.860% at
// 1024^2). The map then never moves with the camera, so no texel snapping is
// needed against crawling edges. A fit to the vertices' light-space
// footprint instead of the box's corners would gain nothing across the sun's
// view (valley's x is the box's) and 1.26x along it on valley (y: 79% of the
// box), for a walk of every vertex whenever the sun moves.
ShadowFit shadow_map_fit(const FrameSpec& s) {
  ShadowFit f;
  if (!s.has_terrain()) return f;
  const Box3& b = s.scene->terrain->mesh.bounds;  // computed once, when the terrain was made
  // The anchor is rounded to float here, so that the pass's float anchor and
  // the camera-relative matrix below agree exactly.
  f.anchor = glm::dvec3(glm::vec3(0.5 * (b.lo + b.hi)));
  const glm::dvec3 lo = b.lo - f.anchor, hi = b.hi - f.anchor;
  // Light view: looking along -sun.
  glm::dvec3 l = glm::normalize(s.sun_direction);
  glm::dvec3 helper = std::abs(l.y) < 0.99 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  glm::dvec3 x = glm::normalize(glm::cross(helper, l));
  glm::dvec3 y = glm::cross(l, x);
  glm::dvec3 tlo(1e300), thi(-1e300);
  for (int i = 0; i < 8; ++i) {
    glm::dvec3 c((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    glm::dvec3 t(glm::dot(c, x), glm::dot(c, y), glm::dot(c, l));
    tlo = glm::min(tlo, t);
    thi = glm::max(thi, t);
  }
  // A flat or degenerate terrain still gets a valid (non-zero) box.
  for (int k = 0; k < 2; ++k)
    if (!(thi[k] - tlo[k] > 1e-3)) tlo[k] -= 1.0, thi[k] += 1.0;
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
  f.light_from_anchor = ortho * m;
  f.texel = (thi.x - tlo.x) / double(std::max(s.shadow_map_size, 1u));
  return f;
}

glm::dmat4 shadow_fit(const FrameSpec& s) {
  if (!s.has_terrain()) return glm::dmat4(1.0);
  const ShadowFit f = shadow_map_fit(s);
  // world - anchor = rel + (camera - anchor).
  glm::dmat4 to_anchor(1.0);
  to_anchor[3] = glm::dvec4(s.camera.position - f.anchor, 1.0);
  return f.light_from_anchor * to_anchor;
}

}  // namespace shafts
