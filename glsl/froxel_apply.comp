#version 450
// The froxel method's per-pixel step (passes/froxel.h; grid layout in
// froxel.glsl): what the shadows remove in front of the pixel's ray end, from
// the pixel's 2 x 2 nodes of each integrated grid (Rayleigh, Mie) at that
// distance, depth-aware (only the nodes whose rays reach that far; without
// that, the plain bilinear fetch leaked the shadow under the terrain into
// the pixels above it: passes/froxel.cpp),
// times the phase functions of the pixel's own direction (the Mie peak is
// far narrower than a cell), taken out of the unshadowed buffer; then
// clamped at zero and counted like every method (shafts_stats.glsl).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D ray_end;  // shafts_ray_end.comp
layout(set = 0, binding = 2) uniform sampler3D froxel_rayleigh;
layout(set = 0, binding = 3) uniform sampler3D froxel_mie;
layout(set = 0, binding = 4, rgba16f) uniform image2D hdr;
layout(set = 0, binding = 5, r32f) uniform writeonly image2D shaft_stats;
layout(push_constant, std430) uniform FroxelPushBlock { FroxelPush pc; };  // shared_types.h
#include "shafts_common.glsl"
#include "shafts_stats.glsl"
#include "froxel.glsl"

void main() {
  shaft_stats_begin();
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (all(lessThan(p, imageSize(hdr)))) {
    vec2 ndc = shaft_ndc(vec2(p) + 0.5, frame);
    vec3 dir;
    view_direction(frame, ndc, dir);
    float t = clamp(texelFetch(ray_end, p, 0).r, 0.0, pc.far);
    // The 2 x 2 nodes around the pixel, bilinear weights, each filtered in
    // depth only (a fetch at its own texel centre across the screen).
    vec2 g = (ndc * 0.5 + 0.5) * vec2(pc.width - 1u, pc.height - 1u);
    ivec2 i0 = clamp(ivec2(floor(g)), ivec2(0), ivec2(pc.width - 2u, pc.height - 2u));
    vec2 f = clamp(g - vec2(i0), 0.0, 1.0);
    float z = froxel_coord(ndc, t).z;
    vec3 r_valid = vec3(0.0), m_valid = vec3(0.0), r_all = vec3(0.0), m_all = vec3(0.0);
    float w_valid = 0.0;
    for (int k = 0; k < 4; ++k) {
      ivec2 ij = i0 + ivec2(k & 1, k >> 1);
      float w = ((k & 1) != 0 ? f.x : 1.0 - f.x) * ((k >> 1) != 0 ? f.y : 1.0 - f.y);
      vec3 uvw = vec3((vec2(ij) + 0.5) / vec2(pc.width, pc.height), z);
      vec3 r = texture(froxel_rayleigh, uvw).rgb, m = texture(froxel_mie, uvw).rgb;
      r_all += w * r;
      m_all += w * m;
      // Depth-aware: a node whose ray ends nearer than this pixel's has gone
      // under the terrain before the pixel's distance (froxel_scatter.glsl).
      if (min(froxel_node_end(ray_end, ij, frame.output_size), pc.far) >= t * 0.999) {
        r_valid += w * r;
        m_valid += w * m;
        w_valid += w;
      }
    }
    // No node reaches the pixel's distance: the plain bilinear mix.
    vec3 rayleigh = w_valid > 1e-4 ? r_valid / w_valid : r_all;
    vec3 mie = w_valid > 1e-4 ? m_valid / w_valid : m_all;
    float nu = dot(dir, frame.sun_dir);
    vec3 missing = frame.atmo.sun_irradiance * t *
                   (rayleigh_phase(nu) * rayleigh + cornette_shanks_phase(nu, frame.atmo.mie_g) * mie);
    vec4 c = imageLoad(hdr, p);
    imageStore(hdr, p, vec4(shaft_clamp(c.rgb - missing * frame.pre_exposure), c.a));
  }
  shaft_stats_end();
}
