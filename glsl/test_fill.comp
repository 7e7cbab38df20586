// Test shader (engine/vk/device_gpu_test.cpp): writes a pattern the test can
// predict exactly in RGBA16F: (x, y, value.x, value.y) per texel.
#version 460
layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 0, binding = 0, rgba16f) uniform writeonly image2D target;
layout(push_constant) uniform Push { vec4 value; } pc;

void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (any(greaterThanEqual(p, imageSize(target)))) return;
  imageStore(target, p, vec4(p.x, p.y, pc.value.x, pc.value.y));
}
