#version 450
// The shaft slices' cull mask, depth bound only, for a device without
// VK_EXT_shader_stencil_export (shafts_cull_mask_body.glsl).
#define SHAFTS_CULL_STENCIL 0
#extension GL_GOOGLE_include_directive : require
#include "shafts_cull_mask_body.glsl"
