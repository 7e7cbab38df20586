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
// small occluder) takes, of the 4 x 4 samples around it (one more line and
// one more sample on each side), the matching one nearest on the screen,
// else the one nearest its depth. With only the four, a pixel of sky on a
// ridge's silhouette whose four samples all lie on the ridge took a terrain
// sample's missing in-scattering per metre (of a ray ending at 12.5 km) times
// its own ray (to pc.far, 35 km), about 3x the missing: at 4096x4096 (the
// stability suite's `--case 4096`) such pixels were a fifth of the
// reference's peak too dark. The pixels that take the wider search grow with
// the edges' length in pixels (a few dozen at 640x480, thousands at
// 4096x4096, none at 64x36). Engelhardt & Dachsbacher ray-march those
// pixels instead; here that march in the same pass cost more than it gained
// (the nearest-depth sample gives the march's shafts-region error to three
// digits): lavapipe runs a branch's code for every SIMD group of 8 pixels
// that has one lane in it, and the march's loops at least once for all of
// them. The wider search is one loop whose trip count is 0 unless the pixel
// needs it (about an eighth more of the pass's time on valley): two nested
// loops of constant count inside the branch are unrolled, and their code
// runs for every pixel.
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

// Where pixel position `pos` projects onto line l: the sample i0 at or before
// it and the weight wi of i0 + 1 (i0 + 1 <= last); false for an invalid line.
bool line_position(int l, vec2 pos, int last, out int i0, out float wi) {
  vec4 a = texelFetch(epipolar_coords, ivec2(l, 0), 0);
  vec4 b = texelFetch(epipolar_coords, ivec2(l, last), 0);
  i0 = 0;
  wi = 0.0;
  if (a.a < 0.5) return false;
  vec2 d = b.xy - a.xy;
  float u = clamp(dot(pos - a.xy, d) / max(dot(d, d), 1e-12), 0.0, 1.0) * float(last);
  i0 = min(int(floor(u)), max(last - 1, 0));
  wi = u - float(i0);
  return true;
}

int wrap_line(int l, int lines) {
  l %= lines;
  return l < 0 ? l + lines : l;
}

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
    for (int k = 0; k < 2; ++k) {
      int l = wrap_line(int(l0) + k, lines);
      float wl = k == 0 ? 1.0 - (f - l0) : f - l0;
      int i0;
      float wi;
      if (!line_position(l, pos, last, i0, wi) || wl <= 0.0) continue;
      for (int j = 0; j < 2; ++j) {
        int i = min(i0 + j, last);
        float w = wl * (j == 0 ? 1.0 - wi : wi);
        if (w <= 0.0) continue;
        float ts = clamp(texelFetch(epipolar_coords, ivec2(l, i), 0).z, 1e-3, pc.far);
        if (!depth_match(ts, t)) continue;
        rayleigh += w * texelFetch(epipolar_rayleigh, ivec2(l, i), 0).rgb;
        mie += w * texelFetch(epipolar_mie, ivec2(l, i), 0).rgb;
        weight += w;
      }
    }
    // Below 1e-3 of the full weight the interpolation rests on a sliver of
    // one sample: the pixel takes, of the 4 x 4 samples around it (one line
    // and one sample farther out on each side), the nearest on the screen
    // that matches its depth, else the one nearest its depth.
    float nearest_miss = 1e30, nearest_d2 = 1e30;
    ivec2 nearest = ivec2(-1);
    // One loop over the 16, its trip count 0 unless the pixel needs it, so
    // that it is not unrolled (unrolled inside a branch it costs the pass as
    // if every pixel ran it; see above).
    for (int q = 0, n = weight > 1e-3 ? 0 : 16; q < n; ++q) {
      int l = wrap_line(int(l0) + q / 4 - 1, lines);
      int i0;
      float wi;
      if (!line_position(l, pos, last, i0, wi)) continue;
      int i = clamp(i0 + q % 4 - 1, 0, last);
      vec4 c = texelFetch(epipolar_coords, ivec2(l, i), 0);
      float ts = clamp(c.z, 1e-3, pc.far);
      // A matching sample sorts before every other (miss 0), the matching
      // ones by screen distance, the others by depth.
      float miss = depth_match(ts, t) ? 0.0 : abs(ts - t) / max(min(ts, t), 1e-3);
      float d2 = dot(c.xy - pos, c.xy - pos);
      if (miss < nearest_miss || (miss == nearest_miss && d2 < nearest_d2)) {
        nearest_miss = miss;
        nearest_d2 = d2;
        nearest = ivec2(l, i);
      }
    }
    if (weight > 1e-3) {
      rayleigh *= t / weight;
      mie *= t / weight;
    } else if (nearest.x >= 0) {
      rayleigh = t * texelFetch(epipolar_rayleigh, nearest, 0).rgb;
      mie = t * texelFetch(epipolar_mie, nearest, 0).rgb;
    }
    float nu = dot(dir, frame.sun_dir);
    vec3 missing = frame.atmo.sun_irradiance * (rayleigh_phase(nu) * rayleigh +
                                                cornette_shanks_phase(nu, frame.atmo.mie_g) * mie);
    vec4 c = imageLoad(hdr, p);
    imageStore(hdr, p, vec4(shaft_clamp(c.rgb - missing * frame.pre_exposure), c.a));
  }
  shaft_stats_end();
}
