// Parameterization of the sky dome table (paper §4.1 and §3: "the color of
// the dome is calculated when the sun altitude or the height of the viewpoint
// is modified"). The dome is indexed by view direction relative to the sun:
// azimuth from the sun's vertical plane (0..pi, the sky is symmetric about it)
// and elevation. Each texel holds eq. 1's Rayleigh and Mie integrals WITHOUT
// the phase functions: for a distant sun the phase angle is the same all along
// a view ray, so F_r and F_m factor out of the integral exactly and are applied
// per pixel (sky.frag), where the Mie peak needs full resolution.
//
// The elevation axis is split at the camera's geometric horizon: rows
// [0, M) look below it (rays end on the ground), rows [M, 2M) above it (rays
// leave the atmosphere). The radiance jumps across the horizon, so the two
// halves are never filtered together, and a sqrt mapping concentrates rows at
// the horizon where the integrals change fastest. Texel centres lie exactly
// on the horizon, the zenith and the nadir.
#ifndef SHAFTS_SKY_DOME_GLSL
#define SHAFTS_SKY_DOME_GLSL

const float kHalfPi = 1.5707963267948966;
const float kPi = SHAFTS_PI;

// Texture coordinates for a view at `elevation` (rad) and `azimuth` from the
// sun (0..pi), when the camera's horizon is at elevation `horizon` (<= 0).
vec2 dome_uv(float elevation, float azimuth, float horizon) {
  const int M = SHAFTS_DOME_HEIGHT / 2;
  float row;
  if (elevation >= horizon) {
    float x = clamp((elevation - horizon) / (kHalfPi - horizon), 0.0, 1.0);
    row = float(M) + sqrt(x) * float(M - 1);
  } else {
    float x = clamp((horizon - elevation) / (horizon + kHalfPi), 0.0, 1.0);
    row = float(M - 1) - sqrt(x) * float(M - 1);
  }
  float col = clamp(azimuth / kPi, 0.0, 1.0) * float(SHAFTS_DOME_WIDTH - 1);
  return vec2((col + 0.5) / float(SHAFTS_DOME_WIDTH), (row + 0.5) / float(SHAFTS_DOME_HEIGHT));
}

// Inverse at texel (col, row): x = elevation, y = azimuth, z = 1 when the ray
// is in the lower half (ends on the ground).
vec3 dome_texel_direction(ivec2 texel, float horizon) {
  const int M = SHAFTS_DOME_HEIGHT / 2;
  float azimuth = float(texel.x) / float(SHAFTS_DOME_WIDTH - 1) * kPi;
  if (texel.y >= M) {
    float s = float(texel.y - M) / float(M - 1);
    return vec3(horizon + s * s * (kHalfPi - horizon), azimuth, 0.0);
  }
  float s = float(M - 1 - texel.y) / float(M - 1);
  return vec3(horizon - s * s * (horizon + kHalfPi), azimuth, 1.0);
}

// Elevation and azimuth-from-sun of a view direction in the camera's local
// frame (up = local zenith).
vec2 dome_angles(vec3 view, vec3 sun, vec3 up) {
  float elevation = asin(clamp(dot(view, up), -1.0, 1.0));
  vec3 a = view - up * dot(view, up);
  vec3 b = sun - up * dot(sun, up);
  float azimuth = atan(length(cross(a, b)), dot(a, b));  // 0..pi; 0 when either is vertical
  return vec2(elevation, azimuth);
}

#endif
