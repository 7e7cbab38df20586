#version 450
// The epipolar method's refinement (passes/epipolar.h): every sample the
// coordinates pass did not mark for the march (epipolar_coords.comp says
// which) is interpolated between the nearest marched samples on either side
// of it along its line, which no discontinuity separates from it (both ends
// of each jump are marched). One thread per sample (x: line, y: sample)
// writes those two indices (equal: marched).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler2D epipolar_coords;  // epipolar_coords.comp
layout(set = 0, binding = 1, rgba32f) uniform writeonly image2D epipolar_sources;
layout(push_constant, std430) uniform EpipolarPushBlock { EpipolarPush pc; };  // shared_types.h

bool marched(int l, int i) { return texelFetch(epipolar_coords, ivec2(l, i), 0).a > 1.5; }

void main() {
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);  // (line, sample)
  if (id.x >= int(pc.lines) || id.y >= int(pc.samples)) return;
  int left = id.y, right = id.y;
  if (!marched(id.x, id.y)) {
    // Both within initial_step: every initial_step-th sample is marched.
    while (left > 0 && !marched(id.x, left)) --left;
    while (right < int(pc.samples) - 1 && !marched(id.x, right)) ++right;
  }
  imageStore(epipolar_sources, id, vec4(float(left), float(right), 0.0, 0.0));
}
