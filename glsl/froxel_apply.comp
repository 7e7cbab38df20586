#version 450
// The froxel method's per-pixel step (passes/froxel.h; grid layout in
// froxel.glsl): what the shadows remove in front of the pixel's ray end, one
// filtered fetch of each integrated grid (Rayleigh, Mie) at that distance,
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
    vec3 uvw = froxel_coord(ndc, t);
    float nu = dot(dir, frame.sun_dir);
    vec3 missing = frame.atmo.sun_irradiance * t *
                   (rayleigh_phase(nu) * texture(froxel_rayleigh, uvw).rgb +
                    cornette_shanks_phase(nu, frame.atmo.mie_g) * texture(froxel_mie, uvw).rgb);
    vec4 c = imageLoad(hdr, p);
    imageStore(hdr, p, vec4(shaft_clamp(c.rgb - missing * frame.pre_exposure), c.a));
  }
  shaft_stats_end();
}
