#version 450
// Paper §5, eq. 7: one sampling slice of the shielded intensity, subtracted
// from the buffer (or summed in fp32), with V and the clouds' G_p.
// The body is shafts_slice_body.glsl.
#define SHAFTS_FULLVOLUME 0
#define SHAFTS_CLOUDS 1
#extension GL_GOOGLE_include_directive : require
#include "shafts_slice_body.glsl"
