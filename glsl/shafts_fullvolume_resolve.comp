#version 450
// The end of the full-volume baseline (Dobashi et al. 2002;
// passes/shafts_fullvolume.h): its slices accumulated the lit in-scattering
// themselves (shafts_accum, RGBA32F), so the unshadowed in-scattering the
// terrain and sky passes put into the offscreen buffer is taken out again and
// the slices' sum put in its place, in fp32:
//   hdr = hdr - inscatter_unshadowed + accum,
// then clamped and counted (shafts_stats.glsl). The unshadowed part is
// recomputed exactly as those passes did it: terrain pixels from the camera's
// scattering volume as terrain.frag (the distance from the depth buffer,
// shafts_ray_end.comp), sky pixels from the dome table as sky.frag. What is left of the buffer is the terrain's surface term times
// g_view (0 on the sky). With clouds the buffer holds only the part of that
// in-scattering the clouds let through along the view ray; the slices gave
// the rest back into accum (shafts_slice.frag), so subtracting the whole
// of it here is right.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "scatter_volume.glsl"
#include "sky_dome.glsl"
#include "view.glsl"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler3D scatter_rayleigh;  // scatter_volume.glsl
layout(set = 0, binding = 2) uniform sampler3D scatter_mie;
layout(set = 0, binding = 3) uniform sampler2D dome_rayleigh;
layout(set = 0, binding = 4) uniform sampler2D dome_mie;
layout(set = 0, binding = 5) uniform sampler2D ray_end;  // shafts_ray_end.comp
layout(set = 0, binding = 6, rgba16f) uniform image2D hdr;
layout(set = 0, binding = 7) uniform sampler2D accum;
layout(set = 0, binding = 8, r32f) uniform writeonly image2D shaft_stats;
#include "shafts_stats.glsl"

vec3 unshadowed_inscatter(ivec2 p) {
  vec2 ndc = (vec2(p) + 0.5) / frame.output_size * 2.0 - 1.0;
  vec2 end = texelFetch(ray_end, p, 0).rg;
  float dist = end.r;
  Atmosphere a = frame.atmo;
  vec3 sun = frame.sun_dir, up = frame.up;
  vec3 inscatter;
  if (end.g > 0.5) {  // terrain
    vec3 dir;
    view_direction(frame, ndc, dir);
    inscatter = aerial_inscatter(scatter_rayleigh, scatter_mie, frame, ndc, dir, dist);
  } else {
    vec3 view;
    view_direction(frame, ndc, view);
    float horizon = -horizon_dip(a.ground_radius, max(frame.camera_altitude, 0.0));
    vec2 angles = dome_angles(view, sun, up);
    vec2 uv = dome_uv(angles.x, angles.y, horizon);
    vec3 ray = textureLod(dome_rayleigh, uv, 0.0).rgb * (1.0 / SHAFTS_DOME_SCALE);
    vec3 mie = textureLod(dome_mie, uv, 0.0).rgb * (1.0 / SHAFTS_DOME_SCALE);
    float c = dot(view, sun);
    inscatter =
        a.sun_irradiance * (rayleigh_phase(c) * ray + cornette_shanks_phase(c, a.mie_g) * mie);
  }
  return inscatter * frame.pre_exposure;
}

void main() {
  shaft_stats_begin();
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (all(lessThan(p, imageSize(hdr)))) {
    vec4 c = imageLoad(hdr, p);
    vec3 lit = texelFetch(accum, p, 0).rgb;
    imageStore(hdr, p, vec4(shaft_clamp(c.rgb - unshadowed_inscatter(p) + lit), c.a));
  }
  shaft_stats_end();
}
