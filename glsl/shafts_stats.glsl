// The end of every shafts method (passes/shafts.h): where the result would
// go below zero (the subtraction overshooting; README: I_v's density) it is
// clamped to zero, and each workgroup (SHAFTS_LOCAL_SIZE^2) writes how many of its pixels were
// clamped to one texel of `shaft_stats` (R32F), which the renderer sums into
// RenderResult::shaft_clamped_pixels. NaN counts as clamped too.
// The including shader declares `shaft_stats` and runs SHAFTS_LOCAL_SIZE^2
// workgroups, one stats texel each.
#ifndef SHAFTS_STATS_GLSL
#define SHAFTS_STATS_GLSL

shared uint shaft_clamped;

void shaft_stats_begin() {
  if (gl_LocalInvocationIndex == 0u) shaft_clamped = 0u;
  barrier();
}

vec3 shaft_clamp(vec3 c) {
  bvec3 ok = greaterThanEqual(c, vec3(0.0));  // false for NaN
  if (!all(ok)) atomicAdd(shaft_clamped, 1u);
  return mix(vec3(0.0), c, ok);
}

void shaft_stats_end() {
  barrier();
  if (gl_LocalInvocationIndex == 0u)
    imageStore(shaft_stats, ivec2(gl_WorkGroupID.xy), vec4(float(shaft_clamped), 0.0, 0.0, 0.0));
}

#endif
