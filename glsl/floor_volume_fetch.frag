#version 450
// `bench --floors`: one filtered fetch of a 3D texture per fragment, its
// result written: what a slice fragment would cost if its I_v were one
// lookup in a camera-space volume at the fragment's (screen position, depth).
layout(location = 0) in vec2 ndc;
layout(set = 0, binding = 0) uniform sampler3D volume;
layout(location = 0) out vec4 color;
void main() {
  vec2 uv = ndc * 0.5 + 0.5;
  color = texture(volume, vec3(uv, 0.37));
}
