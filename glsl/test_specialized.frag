// Test shader: (fragment's constant 0, vertex's constant 1, 0, 1), with
// test_specialized.vert; the defaults give (1, 2, 0, 1).
#version 460
layout(constant_id = 0) const uint kFragmentValue = 1u;
layout(location = 0) flat in uint vertex_value;
layout(location = 0) out vec4 out_color;

void main() { out_color = vec4(float(kFragmentValue), float(vertex_value), 0.0, 1.0); }
