#version 450
// Paper Fig. 1 step 6: the RGBA16F offscreen buffer is copied out. The linear
// image itself is exported untouched for EXR; this pass makes the 8-bit
// display copy (exposure, tonemap, sRGB) with the same function the CPU PNG
// writer uses (tonemap.glsl / engine/core/image_io.cpp).
#extension GL_GOOGLE_include_directive : require
#include "shared_types.h"
#include "tonemap.glsl"

layout(local_size_x = SHAFTS_LOCAL_SIZE, local_size_y = SHAFTS_LOCAL_SIZE) in;
layout(set = 0, binding = 0) uniform FrameBlock { FrameUniforms frame; };
layout(set = 0, binding = 1) uniform sampler2D hdr;
layout(set = 0, binding = 2, rgba8) uniform writeonly image2D ldr;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  ivec2 size = imageSize(ldr);
  if (p.x >= size.x || p.y >= size.y) return;
  vec3 c = texelFetch(hdr, p, 0).rgb / frame.pre_exposure;  // undo the pre-exposure
  // The shader rounds to the 8-bit code itself, the way the CPU does; k/255
  // converts back to exactly k in the UNORM store.
  imageStore(ldr, p, vec4(vec3(tonemap_srgb8(c, frame.exposure)) / 255.0, 1.0));
}
