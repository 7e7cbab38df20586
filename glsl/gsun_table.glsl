// Parameterization of the g_sun table (paper §4.1, eq. 2): the attenuation of
// sunlight reaching a point, indexed by the point's altitude and the sun's
// elevation there. Shared by the pass that fills it (gsun.comp) and every
// shader that reads it, so both sides agree texel for texel.
//
// Decisions (measured in passes/gsun_test / the sky accuracy tests):
// - The sun's elevation is taken relative to the local geometric horizon at
//   that altitude, delta = elevation + horizon_dip(h). Then "the sun sets" is
//   delta = 0 at every altitude, the disk's visible fraction depends on delta
//   alone, and a sqrt mapping puts most texels where g_sun changes fastest
//   (first 2 degrees above the horizon get ~36 of 256 columns).
// - Texels store optical depth (rgb) and the visible fraction of the solar disk
//   (a) rather than the transmittance: optical depth is smooth where the
//   transmittance is exponentially steep, so linear filtering is accurate, and
//   the disk fraction makes g_sun fall continuously to 0 through sunset.
// - The table is RGBA32F: along the horizon the blue transmittance (~5e-5) is
//   below fp16's smallest normal value.
#ifndef SHAFTS_GSUN_TABLE_GLSL
#define SHAFTS_GSUN_TABLE_GLSL

#include "atmosphere.glsl"

const float kGsunDeltaMin = -0.035;                 // rad below the horizon (disk gone)
const float kGsunDeltaMax = 1.5707963 + 0.14;       // zenith plus the largest dip (60 km)

// Texture coordinates with texel centres exactly at the ends of both ranges.
vec2 gsun_uv(Atmosphere a, float h, float delta) {
  float h_top = a.top_radius - a.ground_radius;
  float xh = sqrt(clamp(h / h_top, 0.0, 1.0));
  float xd = sqrt(clamp((delta - kGsunDeltaMin) / (kGsunDeltaMax - kGsunDeltaMin), 0.0, 1.0));
  return vec2((0.5 + xd * float(SHAFTS_GSUN_WIDTH - 1)) / float(SHAFTS_GSUN_WIDTH),
              (0.5 + xh * float(SHAFTS_GSUN_HEIGHT - 1)) / float(SHAFTS_GSUN_HEIGHT));
}

// Inverse of gsun_uv at a texel centre (i, j): (altitude, delta).
vec2 gsun_texel_params(Atmosphere a, ivec2 texel) {
  float h_top = a.top_radius - a.ground_radius;
  float xd = float(texel.x) / float(SHAFTS_GSUN_WIDTH - 1);
  float xh = float(texel.y) / float(SHAFTS_GSUN_HEIGHT - 1);
  return vec2(xh * xh * h_top, kGsunDeltaMin + xd * xd * (kGsunDeltaMax - kGsunDeltaMin));
}

// g_sun at altitude h for a sun at zenith cosine mu_s there (eq. 2 times the
// visible fraction of the disk).
vec3 gsun_lookup(sampler2D table, Atmosphere a, float h, float mu_s) {
  float elevation = asin(clamp(mu_s, -1.0, 1.0));
  float delta = elevation + horizon_dip(a.ground_radius, max(h, 0.0));
  vec4 t = textureLod(table, gsun_uv(a, h, delta), 0.0);
  return exp(-t.rgb) * t.a;
}

#endif
