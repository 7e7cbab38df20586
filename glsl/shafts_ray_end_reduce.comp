#version 450
// The ray ends of reduced-resolution shafts (passes/shafts_reduced.h): each
// texel of the reduced image takes the FARTHEST end (r) of the full-resolution
// pixels it covers, so the slices drawn at that texel reach behind every one
// of them and no shadow in front of any of them is lost; the upsample
// (shafts_upsample.comp) then weights the texel by how close its end is to
// each full-resolution pixel's own. g is the NEAREST end of the same pixels
// (not the terrain flag of the full-resolution image): the slices sum in
// alpha what lies beyond it, which the upsample takes off in proportion for
// a pixel whose ray ends between the two. A reduced texel x covers the full pixels whose centres fall in it:
// [floor(x W / w), ceil((x + 1) W / w)) for any W / w, odd sizes included.
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform sampler2D ray_end;  // full resolution, shafts_ray_end.comp
layout(set = 0, binding = 1, rg32f) uniform writeonly image2D reduced;

void main() {
  ivec2 q = ivec2(gl_GlobalInvocationID.xy);
  ivec2 rs = imageSize(reduced), fs = textureSize(ray_end, 0);
  if (any(greaterThanEqual(q, rs))) return;
  vec2 ratio = vec2(fs) / vec2(rs);
  // Pixel centres p + 0.5 in [q, q + 1) * ratio: p in [ceil(q r - 0.5), ceil((q + 1) r - 0.5)).
  ivec2 lo = clamp(ivec2(ceil(vec2(q) * ratio - 0.5)), ivec2(0), fs - 1);
  ivec2 hi = clamp(ivec2(ceil(vec2(q + 1) * ratio - 0.5)), lo + 1, fs);
  float far = 0.0, near = 1e30;
  for (int y = lo.y; y < hi.y; ++y)
    for (int x = lo.x; x < hi.x; ++x) {
      float r = texelFetch(ray_end, ivec2(x, y), 0).r;
      far = max(far, r);
      near = min(near, r);
    }
  imageStore(reduced, q, vec4(far, near, 0.0, 0.0));
}
