# The shader variants (cmake/shaders.cmake): one glsl/ stage file compiled
# under several names, each with its own defines, where a specialization
# constant cannot do it (a binding or an image format that only one variant
# has, an extension only some devices have).
#   shafts_shader_variant(NAME SOURCE DEFINE=VALUE...)

# Paper §4.2's clouds in a fisheye view, per-pixel ray march: without
# terrain, and hidden where the terrain covers the pixel.
shafts_shader_variant(clouds_march.frag clouds_march.frag CLOUDS_MARCH_DEPTH=0)
shafts_shader_variant(clouds_march_depth.frag clouds_march.frag CLOUDS_MARCH_DEPTH=1)
# Paper §4.2 (Fig. 1 step 4b): one eye-view slice of the cloud, and the same
# also summing the view optical-depth moments the slice-based shafts read.
shafts_shader_variant(clouds_slice.frag clouds_slice.frag CLOUDS_VIEW_MOMENTS=0)
shafts_shader_variant(clouds_slice_moments.frag clouds_slice.frag CLOUDS_VIEW_MOMENTS=1)

# Paper Fig. 1 steps 2-3: the terrain, without and with clouds (their G_p on
# its surface; a frame without clouds has no attenuation buffer to bind).
shafts_shader_variant(terrain.frag terrain.frag SHAFTS_TERRAIN_CLOUDS=0)
shafts_shader_variant(terrain_clouds.frag terrain.frag SHAFTS_TERRAIN_CLOUDS=1)

# Paper §5's sampling slices: eq. 7's shielded intensity (subtract) and the
# full-volume baseline (Dobashi et al. 2002), each with terrain visibility V
# only or with V and the clouds' G_p.
shafts_shader_variant(shafts_subtract.frag shafts_slice.frag SHAFTS_FULLVOLUME=0 SHAFTS_CLOUDS=0)
shafts_shader_variant(shafts_subtract_clouds.frag shafts_slice.frag
                      SHAFTS_FULLVOLUME=0 SHAFTS_CLOUDS=1)
shafts_shader_variant(shafts_fullvolume.frag shafts_slice.frag SHAFTS_FULLVOLUME=1 SHAFTS_CLOUDS=0)
shafts_shader_variant(shafts_fullvolume_clouds.frag shafts_slice.frag
                      SHAFTS_FULLVOLUME=1 SHAFTS_CLOUDS=1)
# The slices' cull mask: both bounds, or the depth bound only for a device
# without VK_EXT_shader_stencil_export.
shafts_shader_variant(shafts_cull_mask.frag shafts_cull_mask.frag SHAFTS_CULL_STENCIL=1)
shafts_shader_variant(shafts_cull_mask_depth.frag shafts_cull_mask.frag SHAFTS_CULL_STENCIL=0)
# The cull mask's shadowed ranges: terrain only, terrain and clouds.
shafts_shader_variant(shafts_cull_ranges.comp shafts_cull_ranges.comp SHAFTS_CULL_CLOUDS=0)
shafts_shader_variant(shafts_cull_ranges_clouds.comp shafts_cull_ranges.comp SHAFTS_CULL_CLOUDS=1)
# The depth-aware blur of the shielded sum: an RGBA16F or RGBA32F sum, without
# and with clouds.
shafts_shader_variant(shafts_blur.comp shafts_blur.comp
                      SHAFTS_BLUR_FORMAT=rgba16f SHAFTS_BLUR_CLOUDS=0)
shafts_shader_variant(shafts_blur_clouds.comp shafts_blur.comp
                      SHAFTS_BLUR_FORMAT=rgba16f SHAFTS_BLUR_CLOUDS=1)
shafts_shader_variant(shafts_blur32.comp shafts_blur.comp
                      SHAFTS_BLUR_FORMAT=rgba32f SHAFTS_BLUR_CLOUDS=0)
shafts_shader_variant(shafts_blur32_clouds.comp shafts_blur.comp
                      SHAFTS_BLUR_FORMAT=rgba32f SHAFTS_BLUR_CLOUDS=1)

# The other shaft methods, each without and with clouds: the per-pixel ray
# march (the reference), the froxels' cells, and epipolar sampling's march,
# also classified by the min/max trees.
shafts_shader_variant(raymarch.comp raymarch.comp SHAFTS_CLOUDS=0)
shafts_shader_variant(raymarch_clouds.comp raymarch.comp SHAFTS_CLOUDS=1)
shafts_shader_variant(froxel_scatter.comp froxel_scatter.comp SHAFTS_CLOUDS=0)
shafts_shader_variant(froxel_scatter_clouds.comp froxel_scatter.comp SHAFTS_CLOUDS=1)
shafts_shader_variant(epipolar_march.comp epipolar_march.comp
                      SHAFTS_CLOUDS=0 SHAFTS_EPIPOLAR_TREES=0)
shafts_shader_variant(epipolar_march_clouds.comp epipolar_march.comp
                      SHAFTS_CLOUDS=1 SHAFTS_EPIPOLAR_TREES=0)
shafts_shader_variant(epipolar_march_trees.comp epipolar_march.comp
                      SHAFTS_CLOUDS=0 SHAFTS_EPIPOLAR_TREES=1)
shafts_shader_variant(epipolar_march_clouds_trees.comp epipolar_march.comp
                      SHAFTS_CLOUDS=1 SHAFTS_EPIPOLAR_TREES=1)
