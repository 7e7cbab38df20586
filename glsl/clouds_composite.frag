#version 450
// Paper §4.2 (Fig. 1 step 4b): the eye-view slices, accumulated in their own
// buffer (premultiplied radiance, alpha = opacity), go over what the sky and
// terrain passes left in the offscreen buffer:
//   hdr = clouds.rgb + (1 - clouds.a) hdr     (Blend::PremultipliedOver)
// so the clouds attenuate the sky and the terrain behind them. Where no slice
// drew, clouds = 0 and hdr is left exactly as it was.
#extension GL_GOOGLE_include_directive : require

layout(set = 0, binding = 0) uniform sampler2D clouds;
layout(location = 0) in vec2 ndc;
layout(location = 0) out vec4 out_color;

void main() { out_color = texelFetch(clouds, ivec2(gl_FragCoord.xy), 0); }
