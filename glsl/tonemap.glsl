// The PNG tonemap on the GPU: the same function, in float, as engine/core/image_io.cpp
// (tonemap_channel / tonemap_to_srgb / tonemap_to_srgb8). Change both or neither;
// a test compares them.
//
//   x = value * exposure
//   NaN and x <= 0      -> 0
//   x capped at 64      (the curve is already 1 from x ~= 7.24; keeps +Inf and huge
//                        values from making Inf / Inf = NaN)
//   ACES filmic fit, Narkowicz 2015: x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14),
//                        clamped to [0, 1], per channel
//   exact sRGB OETF:     12.92 c for c <= 0.0031308, else 1.055 c^(1/2.4) - 0.055
//
// GPU division and pow are not correctly rounded (Vulkan allows a few ulp), so results
// can differ from the CPU in the last bits, and an 8-bit code by one where the value
// lies within that of a rounding boundary.
#ifndef SHAFTS_TONEMAP_GLSL
#define SHAFTS_TONEMAP_GLSL

float aces_narkowicz(float x) {
  // The denominator has no real root: no division by zero for any x.
  const float a = 2.51, b = 0.03, c = 2.43, d = 0.59, e = 0.14;
  return clamp((x * (a * x + b)) / (x * (c * x + d) + e), 0.0, 1.0);
}

float srgb_oetf(float linear) {
  if (isnan(linear) || !(linear > 0.0)) return 0.0;
  if (linear >= 1.0) return 1.0;
  if (linear <= 0.0031308) return 12.92 * linear;
  return 1.055 * pow(linear, 0.41666666666666667) - 0.055;  // exponent 1 / 2.4
}

float tonemap_srgb_channel(float value, float exposure) {
  float x = value * exposure;
  if (isnan(x) || !(x > 0.0)) return 0.0;
  x = min(x, 64.0);
  return srgb_oetf(aces_narkowicz(x));
}

// Linear radiance -> sRGB-encoded 0..1, before 8-bit rounding.
vec3 tonemap_srgb(vec3 linear_rgb, float exposure) {
  return vec3(tonemap_srgb_channel(linear_rgb.r, exposure),
              tonemap_srgb_channel(linear_rgb.g, exposure),
              tonemap_srgb_channel(linear_rgb.b, exposure));
}

// The 8-bit codes with the CPU's rounding (round half up). Writing tonemap_srgb into a
// UNORM attachment instead leaves the rounding to the hardware, which Vulkan lets pick
// either neighbouring code.
uvec3 tonemap_srgb8(vec3 linear_rgb, float exposure) {
  return uvec3(tonemap_srgb(linear_rgb, exposure) * 255.0 + 0.5);
}

#endif  // SHAFTS_TONEMAP_GLSL
