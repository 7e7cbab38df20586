// The per-slice push constants of the slice passes (passes/shafts.cpp,
// draw_slices): the slice's polygon in normalised device coordinates (the
// plane clipped to the shielded bound and the view frustum on the CPU, at most
// 12 vertices, drawn as a triangle fan) and the plane's distance along the
// slice normal. 112 bytes of the 128 every device has.
#ifndef SHAFTS_SLICE_GLSL
#define SHAFTS_SLICE_GLSL

layout(push_constant) uniform SlicePush {
  vec4 polygon[6];  // vertex 2i in .xy, 2i + 1 in .zw
  vec4 slice;       // x: D_k = dot(rel, n) of the plane (m), y: vertex count,
                    // z: its slab's thickness dD_k along n (m)
}
pc;

#endif
