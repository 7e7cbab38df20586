#version 450
// Paper §5: one sampling slice (passes/shafts.cpp). The polygon comes from the
// push constants; vertex i of the fan's triangle j is polygon vertex
// 0, j + 1, j + 2. Depth is not used: the fragment shader finds the point on
// the pixel's view ray from the plane's distance itself.
#extension GL_GOOGLE_include_directive : require
#include "shafts_slice.glsl"

void main() {
  int tri = gl_VertexIndex / 3, corner = gl_VertexIndex % 3;
  int v = corner == 0 ? 0 : tri + corner;
  gl_Position = vec4(pc.polygon[v], 0.0, 1.0);
}
