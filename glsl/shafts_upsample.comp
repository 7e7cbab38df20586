#version 450
// The end of `subtract` and `subtract32` at a reduced shaft scale
// (passes/shafts_reduced.h): the shielded sum, accumulated at reduced
// resolution, brought back to each full-resolution pixel by a joint bilateral
// upsample guided by the ray ends, then subtracted from the offscreen buffer
// in fp32, clamped and counted as shafts_resolve.comp does.
//
// Each pixel takes the 2 x 2 reduced texels around its centre, weighted by
// the bilinear weight times exp(-(d / kSigma)^2), where d is how far, relative
// to the pixel's own ray end, that end lies outside the texel's range of ends
// (the nearest and farthest of the pixels it covers,
// shafts_ray_end_reduce.comp; 0 inside it). A texel's sum runs to its
// farthest end; for a pixel ending sooner the part beyond is taken off in
// proportion (without it, terrain pixels beside valley's silhouettes came out
// 28% too dark in shadow: the pixels of a texel differ most in depth there). Where no texel's
// end is near (every weight below kMinWeight: a pixel on a thin ridge whose
// texels all reach the sky behind it), it takes the texel whose end is
// nearest (nearest-depth upsampling). So a terrain pixel next to a
// silhouette reads the terrain texels beside it, never a texel whose sum ran
// on into the sky behind the mountain, and the sky reads the sky's.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler2D accum;             // reduced shielded sum
layout(set = 0, binding = 1) uniform sampler2D ray_end;           // full resolution
layout(set = 0, binding = 2) uniform sampler2D ray_end_reduced;   // the slices' (farthest) ends
layout(set = 0, binding = 3, rgba16f) uniform image2D hdr;
layout(set = 0, binding = 4, r32f) uniform writeonly image2D shaft_stats;
#include "shafts_stats.glsl"

// The relative distance of the pixel's ray end outside a texel's range at
// which the texel's weight falls to 1/e: 0.1 is the error's minimum between
// 0.03 and 1, against the converged reference and against the full scale
// alike (tests/shafts_test.cpp,
// ShaftHalfScaleAgainstTheReferenceAndAlongSilhouettes).
const float kSigma = 0.1;
const float kMinWeight = 1e-3;

void main() {
  shaft_stats_begin();
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  ivec2 fs = imageSize(hdr), rs = textureSize(accum, 0);
  if (all(lessThan(p, fs))) {
    float rp = texelFetch(ray_end, p, 0).r;
    // The pixel centre in reduced texel coordinates, less half a texel: the
    // 2 x 2 texels whose centres surround it.
    vec2 u = (vec2(p) + 0.5) * (vec2(rs) / vec2(fs)) - 0.5;
    ivec2 i0 = ivec2(floor(u));
    vec2 f = u - vec2(i0);
    vec3 sum = vec3(0.0), nearest = vec3(0.0);
    float wsum = 0.0, best = 1e30;
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        ivec2 q = clamp(i0 + ivec2(i, j), ivec2(0), rs - 1);
        vec4 a = texelFetch(accum, q, 0);
        vec2 e = texelFetch(ray_end_reduced, q, 0).rg;  // farthest, nearest end
        // The texel's sum runs to its farthest end; the part beyond its
        // nearest end (alpha, in green) is taken off in proportion to how much
        // sooner this pixel's ray ends, assuming the far part's colour is the
        // whole sum's.
        float beyond = clamp((e.r - rp) / max(e.r - e.g, 1e-6), 0.0, 1.0);
        vec3 v = a.rgb * (1.0 - beyond * clamp(a.a / max(a.g, 1e-30), 0.0, 1.0));
        // How far this pixel's end lies outside the texel's range of ends.
        float d = max(max(e.g - rp, rp - e.r), 0.0) / max(rp, 1e-3);
        float wb = (i == 0 ? 1.0 - f.x : f.x) * (j == 0 ? 1.0 - f.y : f.y);
        float w = wb * exp(-(d * d) / (kSigma * kSigma));
        sum += w * v;
        wsum += w;
        if (d < best) {
          best = d;
          nearest = v;
        }
      }
    vec3 shielded = wsum > kMinWeight ? sum / wsum : nearest;
    vec4 c = imageLoad(hdr, p);
    imageStore(hdr, p, vec4(shaft_clamp(c.rgb - shielded), c.a));
  }
  shaft_stats_end();
}
