#version 450
// Paper §5's baseline (Dobashi et al. 2002): one sampling slice of the lit
// in-scattering, added to the buffer, with V and the clouds' G_p.
// The body is shafts_slice_body.glsl.
#define SHAFTS_FULLVOLUME 1
#define SHAFTS_CLOUDS 1
#extension GL_GOOGLE_include_directive : require
#include "shafts_slice_body.glsl"
