// Test shader: test_fullscreen.vert's triangle, handing its specialization
// constant 1 to the fragment stage (test_specialized.frag), so that a readback
// shows what each stage was given.
#version 460
layout(constant_id = 1) const uint kVertexValue = 2u;
layout(location = 0) flat out uint vertex_value;

void main() {
  vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);  // (0,0) (2,0) (0,2)
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
  vertex_value = kVertexValue;
}
