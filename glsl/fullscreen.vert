#version 450
// One triangle that covers the viewport (no vertex buffer). Used by every
// full-screen fragment pass. z is a push-free constant: 0 is the far plane of
// the renderer's reverse-Z projection, so a depth test EQUAL against a cleared
// depth of 0 shades only pixels no geometry covered.
layout(location = 0) out vec2 ndc;
void main() {
  vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
  ndc = p * 2.0 - 1.0;
  gl_Position = vec4(ndc, 0.0, 1.0);
}
