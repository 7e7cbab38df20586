// Test shader (engine/vk/device_gpu_test.cpp, tests/sync_validation_test.cpp):
// dst = src, reading a `readonly` storage image; no push constants.
// readonly matters: synchronization validation classifies a storage image
// the shader can write as written (never read), and it suppresses
// write-after-write hazards between descriptor accesses, so only a read-only
// binding makes a missing compute->compute barrier visible.
#version 460
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba16f) uniform readonly image2D src;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D dst;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(dst)))) return;
  imageStore(dst, p, imageLoad(src, p));
}
