#version 450
// The epipolar method's samples (passes/epipolar.h; lines in epipolar.glsl):
// one thread per sample (x: its line, y: the sample along it, so that the
// SIMD lanes of lavapipe, which run along x, take the same sample of adjacent
// lines and the march's marked rows keep every lane busy) writes its screen
// point (pixels), the ray end of the pixel it falls in (the terrain's depth,
// or the sky's far end), and in alpha 0 for a sample of an invalid line, 2
// for one the refinement marches, 1 for the others.
//
// Marched (Engelhardt & Dachsbacher 2010, §4): the initial samples (every
// pc.initial_step-th along its line, the first and the last) and both ends
// of every depth discontinuity, where the ray end jumps between neighbours
// by more than pc.depth_threshold of the nearer (the missing in-scattering
// may jump there too, and interpolating across it would smear the shadow of
// the near surface onto the far one). Ray ends are compared clamped to
// pc.far: past it nothing is missing, so the sky and far terrain need no
// extra samples. Each thread finds its neighbours' ray ends itself (three
// fetches) rather than in a pass of its own.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D ray_end;  // shafts_ray_end.comp
layout(set = 0, binding = 2, rgba32f) uniform writeonly image2D epipolar_coords;
layout(push_constant, std430) uniform EpipolarPushBlock { EpipolarPush pc; };  // shared_types.h
#include "epipolar.glsl"

float ray_end_at(vec2 p) {
  ivec2 px = clamp(ivec2(floor(p)), ivec2(0), ivec2(frame.output_size) - 1);
  return texelFetch(ray_end, px, 0).r;
}

bool jump(float a, float b) {
  a = clamp(a, 0.0, pc.far);
  b = clamp(b, 0.0, pc.far);
  return abs(a - b) > pc.depth_threshold * max(min(a, b), 1e-3);
}

void main() {
  uvec2 id = gl_GlobalInvocationID.xy;  // (line, sample)
  if (id.x >= pc.lines || id.y >= pc.samples) return;
  vec2 start, end;
  bool valid = epipolar_line(id.x, start, end);
  int i = int(id.y), last = int(pc.samples) - 1;
  vec2 step = (end - start) / float(max(last, 1));
  vec2 p = start + float(i) * step;
  float t = ray_end_at(p);
  bool marched = i == 0 || i == last || i % int(pc.initial_step) == 0 ||
                 jump(t, ray_end_at(p - step)) || jump(t, ray_end_at(p + step));
  imageStore(epipolar_coords, ivec2(id), vec4(p, t, !valid ? 0.0 : marched ? 2.0 : 1.0));
}
