#version 450
// The depth-aware blur of the subtract methods' shielded sum after
// interleaved slices (passes/shafts_blur.h), one axis per pass (push
// constant axis: (1, 0), then (0, 1)). Its variants shafts_blur{,32}{,_clouds}.comp
// (cmake/shader_variants.cmake) define SHAFTS_BLUR_FORMAT (the sum's storage
// format) and SHAFTS_BLUR_CLOUDS.
//
// Kernel: taps -2 .. 2 weighted 1/2, 1, 1, 1, 1/2. Taps -2 and +2 fall on the
// same column of the 4 x 4 offset pattern (glsl/shafts_interleave.glsl), so
// each of the pattern's columns gets a quarter of the weight, and after both
// passes each of its 16 offsets a sixteenth: where the shafts are smooth the
// pattern's noise averages out exactly.
//
// Depth awareness: a tap's weight falls as exp(-(e / (kSigma t_p))^2), with e
// how far its ray end lies from the end predicted for it by the pixel's own
// end t_p and the smaller of the pixel's two one-sided slopes. The
// prediction follows a sloping surface (ground seen at a grazing angle
// changes its distance by ~10% a pixel there), and the smaller slope is the
// surface's own at a silhouette, where the other one jumps; so a pixel next
// to a silhouette takes nothing from across it. With clouds, a tap also
// counts only as much as the clouds' whole view transmittance along its ray
// matches the pixel's (exp(-(dT / kSigmaClouds)^2)): the ray ends do not see
// a cloud's edge, and behind the cloud the shafts are hidden (T_c).
//
// Beside a silhouette the window is one-sided, and a mean of the taps is
// biased by the slope of the sum across the window. Two things take it out:
// - what is fitted is the sum per metre of ray (over the tap's ray end),
//   scaled back by the pixel's own end: on valley's slopes the sum follows
//   the ray end within a few per cent; as a plain mean, at a fold of valley
//   (fov 12, 960 x 540) the pixels either side of the edge came out 1.5%
//   brighter and darker, a thin line along every fold;
// - the taps are fitted with a weighted line, taken at the pixel, rather
//   than averaged: below valley's ridges the shield rises steeply away from
//   the sky, and the one-sided mean gave the terrain beside the sky 14% too
//   much (tests/shafts_test.cpp, ShaftInterleavedSlices*: relative L1 there
//   0.178 with the mean, 0.088 with the fit, 0.123 for a depth-blind blur).
//   Over a whole window the weights are symmetric and the fit is the mean.
//   It keeps the pattern balanced: after a whole x pass every row of the
//   pattern has the same mean (see glsl/shafts_interleave.glsl), and a
//   one-sided x pass gives every row the same weights per column, whose
//   columns have the same means.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler2D shielded;  // the sum (or the first pass's)
layout(set = 0, binding = 1) uniform sampler2D ray_end;   // of the same size (r: the end)
layout(set = 0, binding = 2, SHAFTS_BLUR_FORMAT) uniform writeonly image2D blurred;
#if SHAFTS_BLUR_CLOUDS
layout(set = 0, binding = 3) uniform sampler2D cloud_view_moments;  // the output's size
#endif
layout(push_constant, std430) uniform BlurPushBlock { ShaftBlurPush pc; };

// Relative error of the predicted ray end at which a tap's weight is 1/e.
// Measured: tests/shafts_test.cpp, ShaftInterleavedSlices* (the value is
// discussed at passes/shafts_blur.h).
const float kSigma = 0.05;
const float kSigmaClouds = 0.1;

float end_at(ivec2 q) { return texelFetch(ray_end, q, 0).r; }

#if SHAFTS_BLUR_CLOUDS
// The clouds' transmittance along the whole ray of texel q (the full-
// resolution pixel under its centre, as the slices read it).
float clouds_at(ivec2 q, vec2 size) {
  vec2 full = vec2(textureSize(cloud_view_moments, 0));
  return exp(-texelFetch(cloud_view_moments, ivec2((vec2(q) + 0.5) * (full / size)), 0).r);
}
#endif

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  ivec2 size = imageSize(blurred);
  if (any(greaterThanEqual(p, size))) return;
  ivec2 axis = ivec2(pc.axis_x, pc.axis_y);
  float t = end_at(p);
  // The one-sided slopes (a missing side: the other one).
  bool has_prev = all(greaterThanEqual(p - axis, ivec2(0)));
  bool has_next = all(lessThan(p + axis, size));
  float prev = has_prev ? t - end_at(p - axis) : 0.0;
  float next = has_next ? end_at(p + axis) - t : 0.0;
  if (!has_prev) prev = next;
  if (!has_next) next = prev;
  float slope = abs(prev) < abs(next) ? prev : next;
  float scale = kSigma * max(abs(t), 1.0);
#if SHAFTS_BLUR_CLOUDS
  float clouds = clouds_at(p, vec2(size));
#endif
  // A weighted linear fit v(j) = a + b j over the taps (per metre, see
  // above), taken at j = 0. Over a whole window (symmetric weights) it is the
  // weighted mean; over a one-sided one beside a silhouette it takes out the
  // slope the mean would leave in (see above).
  vec4 t0 = vec4(0.0), t1 = vec4(0.0);
  float s0 = 0.0, s1 = 0.0, s2 = 0.0;
  for (int j = -2; j <= 2; ++j) {
    ivec2 q = p + j * axis;
    if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size))) continue;
    float e = (end_at(q) - (t + float(j) * slope)) / scale;
    float w = (abs(j) == 2 ? 0.5 : 1.0) * exp(-e * e);
#if SHAFTS_BLUR_CLOUDS
    float dc = (clouds_at(q, vec2(size)) - clouds) / kSigmaClouds;
    w *= exp(-dc * dc);
#endif
    vec4 v = texelFetch(shielded, q, 0) / max(end_at(q), 1.0);
    float fj = float(j);
    t0 += w * v;
    t1 += (w * fj) * v;
    s0 += w;
    s1 += w * fj;
    s2 += w * fj * fj;
  }
  // s0 >= 1 (the pixel's own tap); det is 0 only when no other tap counts.
  // A shielded sum is never negative: an extrapolated one is cut at 0.
  float det = s0 * s2 - s1 * s1;
  vec4 a = det > 1e-3 * s0 * s2 ? (s2 * t0 - s1 * t1) / det : t0 / s0;
  imageStore(blurred, p, max(a, vec4(0.0)) * max(t, 1.0));
}
