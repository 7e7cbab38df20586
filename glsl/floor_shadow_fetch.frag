#version 450
// `bench --floors`: one hardware shadow compare (2x2 PCF through the
// shadow_compare sampler, as the terrain and the slices look up the shadow
// map) per fragment, its result written, so the fetch cannot be left out.
layout(location = 0) in vec2 ndc;
layout(set = 0, binding = 0) uniform sampler2DShadow shadow_map;
layout(location = 0) out vec4 color;
void main() {
  vec2 uv = ndc * 0.5 + 0.5;
  color = vec4(texture(shadow_map, vec3(uv, 0.5)));
}
