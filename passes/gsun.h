// Paper §4.1, eq. 2 (Fig. 1, precomputation before step 1): the attenuation
// ratio g_sun of sunlight, precomputed "as two-dimensional texture with the
// height and the sun altitude". Layout and decisions: glsl/gsun_table.glsl.
// The table depends only on the atmosphere, so the renderer keeps it across
// frames (an imported image) and runs this pass only when the atmosphere changes.
#pragma once
#include "engine/graph/graph.h"

namespace shafts {

ImageDesc gsun_table_desc();
// Writes every texel of `table`; returns its new version.
ImageHandle gsun_pass(Graph& g, ImageHandle table);

}  // namespace shafts
