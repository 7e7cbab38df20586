// Interleaved sampling of the subtract methods' slices (Keller & Heidrich
// 2001, "Interleaved sampling"): each pixel samples every slice's slab at its
// own offset u in (0, 1) from a fixed 4 x 4 pattern instead of at the slab's
// middle. With the midpoint (paper §5) every pixel of a shadow's edge steps
// at the same slab, and the steps show as bands along the shafts (valley at
// its default n = 83). With the offsets, neighbouring pixels step at 16
// different depths; the depth-aware blur that follows (passes/shafts_blur.h)
// averages each pixel's 4 x 4 neighbourhood, which holds every offset once,
// so where the shafts are smooth a pixel gets the sum of 16 n stratified
// samples. The pattern is fixed (no per-frame randomness): the same inputs
// give the same bytes.
//
// The pattern is a most-perfect magic square of order 4 (ranks 0 .. 15):
//    0  7 12 11
//   13 10  1  6
//    3  4 15  8
//   14  9  2  5
// Every row, every column and every 2 x 2 block (wrapping) sums to 30, i.e.
// averages the middle offset. Where the blur stops at a silhouette it
// averages only the rows (or columns) on one side; with a Bayer matrix, whose
// rows average 5, 9, 6 and 10 sixteenths, those pixels kept a bias that
// changes from row to row and showed as thin lines along every horizontal
// depth edge (valley, fov 12, 960 x 540); with this square the one-sided
// averages are unbiased too.
// Shared by the slice fragment shader (shafts_slice.frag) and the cull
// mask's refinement (shafts_cull_mask.frag), which must test the very
// point the slice samples.
#ifndef SHAFTS_INTERLEAVE_GLSL
#define SHAFTS_INTERLEAVE_GLSL

// The offset of pixel px in (0, 1): (r + 0.5) / 16 for its rank r. The
// square is linear over bits (rank = X(x) ^ Y(y) with X(1) = 7, X(2) = 12,
// Y(1) = 13, Y(2) = 3), so it is computed rather than read from a constant
// array, which lavapipe keeps in memory per fragment.
float shaft_slice_offset(ivec2 px) {
  uint x = uint(px.x) & 3u, y = uint(px.y) & 3u;
  uint r = ((x & 1u) * 7u) ^ ((x >> 1) * 12u) ^ ((y & 1u) * 13u) ^ ((y >> 1) * 3u);
  return (float(r) + 0.5) * (1.0 / 16.0);
}

// The sample's distance in the slab's part [t0, t1] in front of the ray end:
// its middle (SHAFTS_SLICE_OFFSETS_MIDPOINT) or the pixel's offset into it.
float shaft_slab_sample(float t0, float t1, ivec2 px, uint offsets) {
  if (offsets == SHAFTS_SLICE_OFFSETS_INTERLEAVED) return mix(t0, t1, shaft_slice_offset(px));
  return 0.5 * (t0 + t1);
}

#endif
