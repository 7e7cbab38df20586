#version 450
// `bench --floors`: a grid of small triangles from gl_VertexIndex alone (no
// vertex buffer), two per cell of cell x cell pixels, drawn depth-only, once
// per instance at a nearer depth each time (so every instance passes the
// depth test and writes): what a triangle costs to set up and rasterize.
layout(push_constant) uniform Push {
  uvec2 cells;  // columns, rows
  uint instances;
} pc;
void main() {
  uint cell = uint(gl_VertexIndex) / 6u, corner = uint(gl_VertexIndex) % 6u;
  // Two counter-clockwise triangles: (0,0) (1,0) (1,1) and (0,0) (1,1) (0,1).
  const uvec2 offsets[6] =
      uvec2[6](uvec2(0, 0), uvec2(1, 0), uvec2(1, 1), uvec2(0, 0), uvec2(1, 1), uvec2(0, 1));
  vec2 p = vec2(uvec2(cell % pc.cells.x, cell / pc.cells.x) + offsets[corner]) / vec2(pc.cells);
  float z = 1.0 - (float(gl_InstanceIndex) + 1.0) / (float(pc.instances) + 1.0);
  gl_Position = vec4(p * 2.0 - 1.0, z, 1.0);
}
