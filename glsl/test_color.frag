// Test shader: (pixel x, pixel y, color.z, color.w) scaled by color.xy, so a
// readback can check coverage, viewport and blending exactly.
#version 460
layout(push_constant) uniform Push { vec4 color; } pc;
layout(location = 0) out vec4 out_color;

void main() {
  out_color = vec4(floor(gl_FragCoord.xy) * pc.color.xy, pc.color.zw);
}
