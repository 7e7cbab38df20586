#version 450
// Paper §4.2 (Fig. 1 step 4b): one eye-view slice per instance. The slice is
// the polygon where plane k, dot(rel, s) = d_k, cuts the cloud's box (a
// parallelepiped: cloud_box_to_rel, the occupied part of the volume), so slices
// cover only the volume and are clipped by the rasterizer to its screen
// footprint. Every vertex invocation intersects the plane with the box's 12
// edges (at most 6 points, convex), sorts the points by angle around their
// centroid, and emits its own corner of the fan: 4 triangles, 12 vertices;
// fewer points give zero-area triangles, which rasterize nothing.
//
// Per vertex (interpolated, perspective-correct, over the slice): the sunlight
// reaching the point through the air, I_s g_sun (eq. 2, the table), times the
// air's transmittance g_view (eq. 3) from the point to the camera, and the
// air's own Rayleigh and Mie in-scattering between them (eq. 1 without the
// phase functions; integrate_inscatter). These vary slowly over a cloud; the
// phase functions, which do not, are applied per fragment. The unit-cube and
// attenuation-buffer coordinates, affine in the position, are interpolated
// exactly and save the fragments two matrix products.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "scattering.glsl"
#include "cloud_attenuation.glsl"

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(location = 0) out vec3 rel_position;
layout(location = 1) out vec3 unit_position;  // in the volume's unit cube
layout(location = 2) out vec2 sun_uv;         // in the attenuation buffer
layout(location = 3) out vec3 sunlight;       // I_s g_sun at the point times g_view to the camera
layout(location = 4) out vec3 air_rayleigh;   // eq. 1 Rayleigh integral, camera to point
layout(location = 5) out vec3 air_mie;        // eq. 1 Mie integral, camera to point
layout(location = 6) flat out int slice;

// Steps of the per-vertex air integral (as the terrain's aerial perspective).
const int kAirSteps = 48;

const ivec2 kEdges[12] = ivec2[](ivec2(0, 1), ivec2(2, 3), ivec2(4, 5), ivec2(6, 7),  // along x
                                 ivec2(0, 2), ivec2(1, 3), ivec2(4, 6), ivec2(5, 7),  // along y
                                 ivec2(0, 4), ivec2(1, 5), ivec2(2, 6), ivec2(3, 7));  // along z

void main() {
  int k = gl_InstanceIndex;
  slice = k;
  vec3 s = frame.cloud_slice_normal;
  float d = frame.cloud_d_max - (float(k) + 0.5) * frame.cloud_slab_thickness;

  vec3 corner[8];
  float side[8];
  for (int i = 0; i < 8; ++i) {
    corner[i] = (frame.cloud_box_to_rel *
                 vec4(float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1), 1.0)).xyz;
    side[i] = dot(corner[i], s) - d;
  }
  vec3 pts[6];
  int n = 0;
  for (int e = 0; e < 12; ++e) {
    int a = kEdges[e].x, b = kEdges[e].y;
    if ((side[a] < 0.0) != (side[b] < 0.0) && n < 6) {
      pts[n] = mix(corner[a], corner[b], side[a] / (side[a] - side[b]));
      ++n;
    }
  }
  if (n < 3) {  // the plane misses the box (cannot happen for d inside its extent)
    gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
    rel_position = unit_position = sunlight = air_rayleigh = air_mie = vec3(0.0);
    sun_uv = vec2(0.0);
    return;
  }
  // Convex polygon: order by angle around the centroid, in the plane's basis.
  vec3 c = vec3(0.0);
  for (int i = 0; i < n; ++i) c += pts[i];
  c /= float(n);
  vec3 u = normalize(pts[0] - c);
  vec3 w = cross(s, u);
  float angle[6];
  for (int i = 0; i < n; ++i) angle[i] = atan(dot(pts[i] - c, w), dot(pts[i] - c, u));
  for (int i = 1; i < n; ++i) {  // insertion sort, at most 6
    vec3 p = pts[i];
    float a = angle[i];
    int j = i - 1;
    while (j >= 0 && angle[j] > a) {
      pts[j + 1] = pts[j];
      angle[j + 1] = angle[j];
      --j;
    }
    pts[j + 1] = p;
    angle[j + 1] = a;
  }
  int tri = gl_VertexIndex / 3, v = gl_VertexIndex % 3;
  int index = min(v == 0 ? 0 : tri + v, n - 1);
  vec3 rel = pts[index];
  rel_position = rel;
  unit_position = cloud_unit(frame, rel);
  sun_uv = cloud_sun_uv(frame, rel);
  gl_Position = frame.view_proj * vec4(rel, 1.0);

  // The air: as terrain.frag does for a surface point.
  Atmosphere atmo = frame.atmo;
  float R = atmo.ground_radius;
  float h0 = max(frame.camera_altitude, 0.0);
  vec3 up = frame.up, sun = frame.sun_dir;
  float dist = length(rel);
  vec3 dir = rel / max(dist, 1e-6);
  float mu = dot(dir, up), mu_sun = dot(sun, up), nu = dot(dir, sun);
  Inscatter air = integrate_inscatter(atmo, gsun_table, h0, mu, mu_sun, nu, dist, kAirSteps);
  air_rayleigh = air.rayleigh;
  air_mie = air.mie;
  float h_p = altitude_along_ray(R, h0, mu, dist);
  float mu_s_p = zenith_cosine_along_ray(R + h0, R + h_p, mu_sun, nu, dist);
  sunlight = atmo.sun_irradiance * gsun_lookup(gsun_table, atmo, h_p, mu_s_p) * air.transmittance;
}
