#version 450
// `bench --floors`: the cheapest fragment there is, a constant colour, so the
// pass costs what rasterizing and writing RGBA16F cost. Drawn once (fill
// floor) and, additively blended, several times over (blend floor).
layout(location = 0) in vec2 ndc;  // fullscreen.vert's output, unused
layout(location = 0) out vec4 color;
void main() { color = vec4(1.0 / 64.0, 1.0 / 128.0, 1.0 / 256.0, 0.0); }
