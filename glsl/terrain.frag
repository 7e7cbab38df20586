#version 450
// Paper Fig. 1 steps 2-3 (and step 4a's G_p on the ground): the terrain, lit
// by the sun attenuated by g_sun (eq. 2), with surface shadows from the shadow
// map and the clouds' attenuation buffer, seen through the
// atmosphere: aerial perspective along the view ray, Rayleigh + Mie
// in-scattering and extinction (eq. 1 up to the surface) WITHOUT shadows in
// the medium, as the paper does at this step (the shafts pass subtracts the
// shielded part later).
//
// Surface model (the paper does not give one): Lambertian with albedo a,
//   L_surface = a / pi * I_s g_sun(p) (max(n.l, 0) V(p) + ambient),
// where `ambient` is a constant fraction standing in for skylight (not
// shadowed), and V(p) the visibility of the sun: the terrain's shadow map
// and, with clouds (SHAFTS_TERRAIN_CLOUDS 1), G_p, the clouds' transmittance
// toward the sun from their attenuation buffer (paper §4.2), read at the
// surface point as the shafts read it in the air.
//
// Variants (cmake/shader_variants.cmake): terrain.frag (no clouds) and
// terrain_clouds.frag (SHAFTS_TERRAIN_CLOUDS 1): a frame without clouds has
// no attenuation buffer to bind. Both shade a full-screen
// triangle where the terrain's depth is, from the surface buffers that
// terrain_gbuffer.frag wrote (passes/terrain.h: one shading per pixel).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "gsun_table.glsl"
#include "scatter_volume.glsl"
#if SHAFTS_TERRAIN_CLOUDS
#include "cloud_attenuation.glsl"
#endif

layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D gsun_table;
layout(set = 0, binding = 2) uniform sampler2DShadow shadow_map;
layout(set = 0, binding = 3) uniform sampler3D scatter_rayleigh;    // scatter_volume.glsl
layout(set = 0, binding = 4) uniform sampler3D scatter_mie;
layout(set = 0, binding = 5) uniform sampler3D scatter_extinction;
layout(location = 0) in vec2 ndc_in;  // fullscreen.vert's output; gl_FragCoord is used
layout(set = 0, binding = 6) uniform sampler2D terrain_surface;  // terrain_gbuffer.frag
layout(set = 0, binding = 7) uniform sampler2D terrain_face;
#if SHAFTS_TERRAIN_CLOUDS
layout(set = 0, binding = 8) uniform sampler2DArray cloud_attenuation;  // G_p
#endif
layout(location = 0) out vec4 out_color;

// The aerial perspective comes from the camera's scattering volume
// (passes/scatter_volume.h): three filtered fetches instead of a 16-step
// integral per fragment, which was most of the pass's time on lavapipe
// (tests/terrain_test.cpp measures both against the CPU integral).

// Surface shadows: the 3x3 PCF of 2x2 bilinear compares (a tent over 4 x 4
// texels) with a receiver-plane depth bias: each texel is compared with the
// depth the receiver's own plane has at that texel's centre, not with the
// depth at the lookup point. The plane is the rasterised triangle's (the
// derivatives of the interpolated position give it exactly, `face` from
// terrain_gbuffer.frag), mapped into the
// sun's clip space. The shadow map's slope-scaled bias (passes/shadow_map.cpp)
// stays, for the derivatives' rounding at grazing views.
//
// Why the receiver plane: compared at the lookup's depth, the taps need a
// slope bias so large to free a lit flat plane of acne that the ground behind
// a wall is lit again, and a normal offset loses agreement with the exact ray
// test; the receiver plane has neither (a lit flat plane's V exactly 1 at
// every sun elevation, a 4 m wall's shadow from its foot:
// tests/surface_shadow_test.cpp, tests/terrain_test.cpp). Without the slope
// bias the derivatives' rounding tilts the plane into acne again.
// Each tap sits on a texel centre, so it needs one texel, not a bilinear
// 2x2: the pass binds the map with a nearest-filtered compare sampler
// (passes/terrain.cpp). With a power-of-two map that is the linear sampler's
// image bit for bit (a centre's weights are exactly 1 and 0) for less of the
// pass's time; with a map of another size (e.g. 1000) the linear sampler
// leaked weights of ~1e-4 into the neighbours, and nearest compares just the
// texel meant.
float shadow_visibility(vec3 rel, vec3 face) {
  vec4 c = frame.light_view_proj * vec4(rel, 1.0);
  vec3 p = c.xyz / c.w;
  vec2 uv = p.xy * 0.5 + 0.5;
  vec2 size = vec2(textureSize(shadow_map, 0));
  vec2 texel = 1.0 / size;
  // The receiver's plane in the sun's clip space: its normal there is
  // M^-T n for the face normal n (M the light matrix's linear part), and
  // along it dz = -(m.x dX + m.y dY) / m.z with X = 2u - 1, Y = 2v - 1.
  vec3 m = transpose(inverse(mat3(frame.light_view_proj))) * face;
  // A face seen edge-on from the sun (m.z -> 0) is not lit; keep its slope finite.
  float mz = abs(m.z) > 1e-6 * length(m) ? m.z : (m.z < 0.0 ? -1e-6 : 1e-6) * length(m);
  vec2 dz_duv = -2.0 * m.xy / mz;
  // The tent's 4 x 4 texels: 1D weights (1 - f, 1, 1, f) / 3 around the
  // lookup, the same filter as 3x3 taps of 2x2 bilinear compares.
  vec2 s = uv * size - 0.5;
  vec2 i0 = floor(s), f = s - i0;
  float wx[4] = float[4](1.0 - f.x, 1.0, 1.0, f.x);
  float wy[4] = float[4](1.0 - f.y, 1.0, 1.0, f.y);
  float v = 0.0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      vec2 centre = (i0 + vec2(x - 1, y - 1) + 0.5) * texel;
      float z = p.z + dot(dz_duv, centre - uv);
      v += wx[x] * wy[y] * texture(shadow_map, vec3(centre, z));
    }
  return v / 9.0;
}

void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  vec4 surface_texel = texelFetch(terrain_surface, pixel, 0);
  vec3 rel_position = surface_texel.xyz;
  float n_dot_l = surface_texel.w;  // max(n.l, 0)
  Atmosphere a = frame.atmo;
  float R = a.ground_radius;
  float h0 = max(frame.camera_altitude, 0.0);
  vec3 up = frame.up, sun = frame.sun_dir;
  float dist = length(rel_position);
  vec3 dir = rel_position / max(dist, 1e-6);
  float mu = dot(dir, up), mu_sun = dot(sun, up), nu = dot(dir, sun);

  vec2 ndc = gl_FragCoord.xy / frame.output_size * 2.0 - 1.0;
  vec3 inscatter = aerial_inscatter(scatter_rayleigh, scatter_mie, frame, ndc, dir, dist);
  vec3 transmittance = aerial_transmittance(scatter_extinction, frame, ndc, dist);

  float h_p = altitude_along_ray(R, h0, mu, dist);
  float mu_s_p = zenith_cosine_along_ray(R + h0, R + h_p, mu_sun, nu, dist);
  vec3 g_sun = gsun_lookup(gsun_table, a, h_p, mu_s_p);
  float visibility = frame.surface_shadows == SHAFTS_SURFACE_SHADOWS_ON
                         ? shadow_visibility(rel_position, texelFetch(terrain_face, pixel, 0).xyz)
                         : 1.0;
  vec3 lit = vec3(n_dot_l * visibility);
#if SHAFTS_TERRAIN_CLOUDS
  lit *= cloud_transmittance_to_sun(cloud_attenuation, frame, rel_position);
#endif
  vec3 surface = frame.terrain_albedo / SHAFTS_PI * a.sun_irradiance * g_sun *
                 (lit + frame.terrain_ambient);

  out_color = vec4((surface * transmittance + inscatter) * frame.pre_exposure, 1.0);  // pre-exposed
}
