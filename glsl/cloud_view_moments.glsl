// The clouds' transmittance along the view ray, for the passes that run after
// the clouds are composited into the offscreen buffer (the shafts, paper §5,
// eq. 7). Include after shared_types.h.
//
// Why: the shafts take out (or, for the full-volume baseline, put in) the
// in-scattering at points of the view ray. Behind a cloud, or inside it, that
// light reached the eye only through the cloud's view transmittance
// T_c(t): the buffer holds int T_c(t) i_air(t) dt, not int i_air(t) dt
// (glsl/clouds_slice.frag: the background is hidden by the cloud's alpha and
// the haze in front of each slab given back). Without T_c the shafts removed
// light the buffer never held there (cumulus at 320x180, subtract: 644 pixels
// clamped at zero).
//
// What: the cloud_slices pass also sums, into a second colour attachment
// (cloud_view_moments, RGBA32F, output size), three moments of the clouds'
// optical depth along each pixel's ray,
//   m = (sum tau_k, sum tau_k x_k, sum tau_k (x_k^2 + dt_k^2 / 12)),
// with tau_k = sigma dt_k the slab's view optical depth, x_k = t_k - t_ref its
// distance along the ray from the camera less a per-frame reference distance
// (cloud_moments_reference: the camera's distance to the cloud box's centre, so the second
// moment's cancellation, var = m2/m0 - mean^2, works on kilometres rather
// than tens of kilometres), and dt_k^2 / 12 the variance of the slab's own
// extent (its optical depth spread evenly over [t_k - dt/2, t_k + dt/2]): one
// slab alone then has the width it really has, never zero.
//
// Reconstruction: T_c(t) = exp(-tau_total Phi(t)), Phi the CDF of the
// distribution with the moments' mean and variance. Phi is the Epanechnikov
// (parabolic) kernel's CDF, smoothstep over mean +- sqrt(5) sd (that kernel's
// variance is w^2 / 5), not a normal CDF: it is as bell-shaped, costs no
// exp/erf, and it has compact support, so T_c is exactly 1 in front of the
// cloud and exactly exp(-tau_total) behind it (a normal CDF is never exactly
// 0 or 1 and would dim every sample in front of a thick cloud a little).
// Exact for one slab; for a ray through several separate puffs it spreads
// their optical depth over their hull, and for a thick homogeneous cloud its
// front edge starts 0.145 of the crossing early (sqrt(5/12) against 1/2 of
// it), which hides a little shadow just in front of the cloud. Measured
// (tests/shafts_test.cpp, ShaftOpaqueCloudHidesTheShadowsBehindIt): behind an
// opaque cloud the slice methods are within 1.1% of the reference's total.
//
// Blending: the slices are blended with the compositing equation of the
// colour (over or under) on both attachments; the moments are written with
// alpha 0 and the attachment is cleared to 0, so its alpha stays exactly 0 and
// both equations are exactly dst + src on it (over: src + (1 - src.a) dst;
// under: dst + (1 - dst.a) src). No independentBlend feature is needed.
#ifndef SHAFTS_CLOUD_VIEW_MOMENTS_GLSL
#define SHAFTS_CLOUD_VIEW_MOMENTS_GLSL

// What a slab of view optical depth tau, centred at distance t along the ray
// and dt long, adds (rgb; alpha 0, see above).
vec4 cloud_view_moments(FrameUniforms f, float tau, float t, float dt) {
  float x = t - f.cloud_moments_reference;
  return vec4(tau, tau * x, tau * (x * x + dt * dt * (1.0 / 12.0)), 0.0);
}

// T_c from the camera to distance t along the ray, from the pixel's moments m.
float cloud_view_transmittance(FrameUniforms f, vec3 m, float t) {
  if (!(m.x > 0.0)) return 1.0;  // no cloud on this ray (or in front of the terrain)
  float mean = m.y / m.x;
  float w = sqrt(5.0 * max(m.z / m.x - mean * mean, 0.0));
  float x = t - f.cloud_moments_reference - mean;
  float phi = w > 0.0 ? smoothstep(-w, w, x) : step(0.0, x);
  return exp(-m.x * phi);
}

#endif
