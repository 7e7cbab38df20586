// Test shader: the push constant's colour on even pixel columns, discarded on
// odd ones, so a precise occlusion query counts exactly half the fragments
// that the fragment shader ran for.
#version 460
layout(push_constant) uniform Push { vec4 color; } pc;
layout(location = 0) out vec4 out_color;

void main() {
  if ((int(gl_FragCoord.x) & 1) != 0) discard;
  out_color = pc.color;
}
