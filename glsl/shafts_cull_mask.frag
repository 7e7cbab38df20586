#version 450
// The shaft slices' cull mask with both bounds (shafts_cull_mask_body.glsl).
#define SHAFTS_CULL_STENCIL 1
#extension GL_ARB_shader_stencil_export : require
#extension GL_GOOGLE_include_directive : require
#include "shafts_cull_mask_body.glsl"
