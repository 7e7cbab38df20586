#version 450
// The epipolar method's per-pixel step (passes/epipolar.h; lines in
// epipolar.glsl): a pixel lies between two lines (those whose border points
// bracket where the ray from the epipole through it leaves the screen) and,
// on each, between two samples (its projection onto the line). Those four
// samples are weighted bilinearly and, depth-aware, only where their ray end
// lies within pc.depth_threshold (relative) of the pixel's (both clamped to
// pc.far, as the refinement compares them): a sample across a depth edge
// would bring the other surface's shadow. Their per-metre values times the
// pixel's clamped ray end, times the phase functions of the pixel's own
// direction, are taken out of the unshadowed buffer. A pixel none of the
// four match (a depth edge running along the lines, or the far side of a
// small occluder) takes the one nearest its depth. Engelhardt & Dachsbacher
// ray-march those pixels instead; here that march in the same pass cost
// more than it gained (valley 640x480, samples then marched every 16th, one
// run: frame wall 340 -> 268 ms at 64 samples without it; the nearest-depth
// sample gives the march's shafts-region error to three digits, 0.0267 at
// 64 samples, 0.00908 against 0.00906 at 256): lavapipe runs a branch's code
// for every SIMD group of 8 pixels that has one lane in it, and the march's
// loops at least once for all of them.
// Then clamped at zero and counted like every method (shafts_stats.glsl).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D ray_end;            // shafts_ray_end.comp
layout(set = 0, binding = 2) uniform sampler2D epipolar_coords;    // epipolar_coords.comp
layout(set = 0, binding = 3) uniform sampler2D epipolar_rayleigh;  // epipolar_interpolate.comp
layout(set = 0, binding = 4) uniform sampler2D epipolar_mie;
layout(set = 0, binding = 5, rgba16f) uniform image2D hdr;
layout(set = 0, binding = 6, r32f) uniform writeonly image2D shaft_stats;
layout(push_constant, std430) uniform EpipolarPushBlock { EpipolarPush pc; };  // shared_types.h
#include "shafts_common.glsl"
#include "shafts_stats.glsl"
#include "epipolar.glsl"

bool depth_match(float a, float b) { return abs(a - b) <= pc.depth_threshold * max(min(a, b), 1e-3); }

void main() {
  shaft_stats_begin();
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (all(lessThan(p, imageSize(hdr)))) {
    vec2 pos = vec2(p) + 0.5;
    vec3 dir = perspective_direction(frame, shaft_ndc(pos, frame));
    float t_end = texelFetch(ray_end, p, 0).r;
    float t = clamp(t_end, 1e-3, pc.far);
    float f = epipolar_line_coord(pos);
    float l0 = floor(f);
    int lines = int(pc.lines), last = int(pc.samples) - 1;
    vec3 rayleigh = vec3(0.0), mie = vec3(0.0);
    float weight = 0.0;
    // The sample of the four nearest the pixel's depth (relative), for a
    // pixel none of them matches.
    float nearest_miss = 1e30;
    vec3 nearest_r = vec3(0.0), nearest_m = vec3(0.0);
    for (int k = 0; k < 2; ++k) {
      int l = (int(l0) + k) % lines;
      if (l < 0) l += lines;
      float wl = k == 0 ? 1.0 - (f - l0) : f - l0;
      vec4 a = texelFetch(epipolar_coords, ivec2(l, 0), 0);
      vec4 b = texelFetch(epipolar_coords, ivec2(l, last), 0);
      if (a.a < 0.5 || wl <= 0.0) continue;
      vec2 d = b.xy - a.xy;
      float u = clamp(dot(pos - a.xy, d) / max(dot(d, d), 1e-12), 0.0, 1.0) * float(last);
      int i0 = min(int(floor(u)), max(last - 1, 0));
      float wi = u - float(i0);
      for (int j = 0; j < 2; ++j) {
        int i = min(i0 + j, last);
        float w = wl * (j == 0 ? 1.0 - wi : wi);
        if (w <= 0.0) continue;
        float ts = clamp(texelFetch(epipolar_coords, ivec2(l, i), 0).z, 1e-3, pc.far);
        vec3 r = texelFetch(epipolar_rayleigh, ivec2(l, i), 0).rgb;
        vec3 m = texelFetch(epipolar_mie, ivec2(l, i), 0).rgb;
        float miss = abs(ts - t) / max(min(ts, t), 1e-3);
        if (miss < nearest_miss) {
          nearest_miss = miss;
          nearest_r = r;
          nearest_m = m;
        }
        if (!depth_match(ts, t)) continue;
        rayleigh += w * r;
        mie += w * m;
        weight += w;
      }
    }
    // Below 1e-3 of the full weight the interpolation rests on a sliver of
    // one sample: the pixel takes the sample nearest its depth instead.
    if (weight > 1e-3) {
      rayleigh *= t / weight;
      mie *= t / weight;
    } else {
      rayleigh = t * nearest_r;
      mie = t * nearest_m;
    }
    float nu = dot(dir, frame.sun_dir);
    vec3 missing = frame.atmo.sun_irradiance * (rayleigh_phase(nu) * rayleigh +
                                                cornette_shanks_phase(nu, frame.atmo.mie_g) * mie);
    vec4 c = imageLoad(hdr, p);
    imageStore(hdr, p, vec4(shaft_clamp(c.rgb - missing * frame.pre_exposure), c.a));
  }
  shaft_stats_end();
}
