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
// (cloud_view_moments, RGBA32F, output size), two moments of where along
// each pixel's ray the cloud stops the light, each slab weighted by the
// light it stops: its opacity alpha_k = 1 - e^{-tau_k} times T_c in front of
// it (tau_k = sigma dt_k the slab's view optical depth). The blend does the
// weighting (below), so the attachment ends as
//   m = (A, sum w_k x_k, sum w_k (x_k^2 + v_k), A),  w_k = T_c(front_k) alpha_k,
// A = sum w_k = 1 - T_c(end) exactly, x_k = the mean distance along the ray
// at which slab k stops light, less a per-frame reference distance
// (cloud_moments_reference: the camera's distance to the cloud box's centre,
// so the second moment's cancellation, var = m2/A - mean^2, works on
// kilometres rather than tens of kilometres), v_k its variance within the
// slab. Within a slab of constant extinction the stopped light falls off as
// e^{-sigma u} from its front, so x_k and v_k are that truncated
// exponential's (dt/2 and dt^2/12 for a thin slab, 1/sigma from the front
// for an opaque one).
//
// Reconstruction: T_c(t) = 1 - A Phi(t), Phi the CDF of the distribution
// with the moments' mean and variance: the Epanechnikov (parabolic) kernel's
// CDF, smoothstep over mean +- sqrt(5) sd (that kernel's variance is w^2 /
// 5), not a normal CDF: it is as bell-shaped, costs no exp/erf, and it has
// compact support, so T_c is exactly 1 in front of the cloud and exactly
// 1 - A behind it. Since d(1 - T_c) is the distribution the moments
// describe, the reconstruction has the true T_c's integral and first moment
// along the ray, and an opaque cloud's is narrow: its first few mean free
// paths, where the light really stops.
//
// Why not the moments of the optical depth, exp(-tau Phi(t)):
// for an opaque cloud tau is in the hundreds and its distribution spans the
// whole crossing, so Phi reaching 1/tau (T_c = 1/e) happened at the start of
// the support, far in front of the cloud; the smooth cumulus field's
// exponential fringe widened that support further. Measured on cumulus x20
// (tests/shafts_test.cpp, ShaftOpaqueCloudHidesTheShadowsBehindIt, 96 x 54,
// the 12 pixels with the largest error): the old reconstruction reached
// T_c = 0.01 at the ray's entry to the box, 800-1500 m in front of the exact
// T_c's (the CPU march of cloud_reference); the L1 distance between the
// reconstructed and the exact T_c along the ray was 810-1550 m. With these
// moments it is 14-38 m, and T_c = 0.99 / 0.5 / 0.01 lie within 15-90 m of
// the exact ones. The test's error of the subtract methods there fell from
// 0.0197 / 0.0183 to 0.0026 / 0.0010 (with the slice hull fixed,
// passes/shaft_slicing.cpp; 0.0065 / 0.0054 with the old moments). Where a
// translucent puff lies in front of an opaque cloud the two-moment
// distribution still spreads their opacity over both.
//
// Blending: the slices are blended with the compositing equation of the
// colour (over or under) on both attachments, premultiplied, the moments
// with alpha = the slab's opacity, and the attachment is cleared to 0. Both
// equations then weight each slab by the transmittance of the slabs in front
// of it: under (front to back), dst + (1 - dst.a) src with dst.a the opacity
// so far; over (back to front), src + (1 - src.a) dst, each nearer slab
// dimming what lies behind it. No independentBlend feature is needed.
#ifndef SHAFTS_CLOUD_VIEW_MOMENTS_GLSL
#define SHAFTS_CLOUD_VIEW_MOMENTS_GLSL

// What a slab of view optical depth tau and opacity alpha = 1 - e^{-tau},
// centred at distance t along the ray and dt long, adds (see above).
vec4 cloud_view_moments(FrameUniforms f, float tau, float alpha, float t, float dt) {
  // Where in the slab its opacity is taken: for a constant extinction the
  // light it stops is spread as e^{-sigma u} over u in [0, dt] from its front.
  // mean u / dt = 1/tau - 1/(e^tau - 1), var u / dt^2 = 1/tau^2 - e^tau/(e^tau - 1)^2;
  // below tau = 1e-2 their series (1/2 - tau/12, 1/12 - tau^2/240) keep the digits.
  float mu, var;
  if (tau < 1e-2) {
    mu = 0.5 - tau / 12.0;
    var = 1.0 / 12.0 - tau * tau / 240.0;
  } else {
    float e = exp(-tau);  // e^tau/(e^tau - 1)^2 = e^-tau / (1 - e^-tau)^2
    float om = max(1.0 - e, 1e-30);
    mu = 1.0 / tau - e / om;
    var = max(1.0 / (tau * tau) - e / (om * om), 0.0);
  }
  float x = t - 0.5 * dt + mu * dt - f.cloud_moments_reference;
  return alpha * vec4(1.0, x, x * x + var * dt * dt, 1.0);
}

// T_c from the camera to distance t along the ray, from the pixel's moments m.
float cloud_view_transmittance(FrameUniforms f, vec3 m, float t) {
  if (!(m.x > 0.0)) return 1.0;  // no cloud on this ray (or in front of the terrain)
  float mean = m.y / m.x;
  float w = sqrt(5.0 * max(m.z / m.x - mean * mean, 0.0));
  float x = t - f.cloud_moments_reference - mean;
  float phi = w > 0.0 ? smoothstep(-w, w, x) : step(0.0, x);
  return 1.0 - min(m.x, 1.0) * phi;
}

#endif
