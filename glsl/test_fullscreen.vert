// Test shader: one triangle that covers the viewport, from gl_VertexIndex
// alone (no vertex buffer).
#version 460

void main() {
  vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);  // (0,0) (2,0) (0,2)
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
