// Types and constants shared by C++ and GLSL. Included by both: in C++ through
// engine code (namespace shafts::gpu), in GLSL with GL_GOOGLE_include_directive.
//
// Layout: the uniform structs follow std140 and the push-constant structs
// std430 (declared so at their blocks), and every member sits where both
// those rules and a plain C++ struct of glm types put it: a vec3 is always
// followed by a 4-byte scalar (std140 aligns a vec3 to 16 bytes but lets a
// scalar fill its fourth component; C++ packs them the same 16 bytes), a
// mat4 or a group of four scalars starts on 16 bytes, and an explicit pad_*
// member fills what is left of a 16-byte group. The C++ side checks sizeof and
// the offsets of the groups with static_asserts at the end of this file, so
// a member added on one side only fails to build. Flags are uints compared to
// the named constants below, never floats compared to 0.5.
//
// Units: metres, radians, +Y up, ground at y = 0, planet centre at
// (0, -ground_radius, 0).
#ifndef SHAFTS_SHARED_TYPES_H  // GLSL has no #pragma once
#define SHAFTS_SHARED_TYPES_H
#ifdef __cplusplus
#include <glm/glm.hpp>
#include <cstddef>
#include <cstdint>
namespace shafts::gpu {
using vec2 = glm::vec2;
using vec3 = glm::vec3;
using vec4 = glm::vec4;
using uvec3 = glm::uvec3;
using ivec4 = glm::ivec4;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;
using uint = uint32_t;
#endif

// --- Constants of the flag members -------------------------------------------
// FrameUniforms::projection (README, Conventions; glsl/view.glsl).
#define SHAFTS_PROJECTION_PERSPECTIVE 0u
#define SHAFTS_PROJECTION_FISHEYE 1u
// FrameUniforms::surface_shadows: the terrain's shadow-map lookup (paper Fig. 1 step 3).
#define SHAFTS_SURFACE_SHADOWS_OFF 0u
#define SHAFTS_SURFACE_SHADOWS_ON 1u
// FrameUniforms::sun_disc (FrameSpec::sun_disc).
#define SHAFTS_SUN_DISC_OFF 0u
#define SHAFTS_SUN_DISC_ON 1u
// The largest pre-exposed value the sun's disc is stored with: half of fp16's
// 65504, the other half for the sky around it (engine/frame/frame.h, pre_exposure).
#define SHAFTS_SUN_DISC_STORED_MAX 32752.0
// FrameUniforms::cloud_order: the order the cloud slices are composited in
// (passes/clouds.h has the half-angle rule that picks it).
#define SHAFTS_CLOUDS_FRONT_TO_BACK 0u
#define SHAFTS_CLOUDS_BACK_TO_FRONT 1u
// The densities of I_v in the subtract methods' slices (paper §5, eq. 7;
// glsl/shafts_common.glsl, shaft_inscatter): the value of the subtract
// fragment shaders' specialization constant SHAFTS_SPEC_SHAFT_DENSITY
// (glsl/shafts_slice.frag; passes/shafts.cpp, slice_pipeline), not a
// uniform: lavapipe runs both sides of a branch on a uniform per fragment,
// the local density's 16-point quadrature included (with the mode fixed at
// compile time valley's shafts pass takes 0.7x the time, the same image).
#define SHAFTS_DENSITY_CONSTANT 0u  // the paper's constant shaft_rho_r, shaft_rho_m
#define SHAFTS_DENSITY_LOCAL 1u     // the real (altitude-varying) density at the point
#define SHAFTS_SPEC_SHAFT_DENSITY 0 // its constant_id
// Whether I_v includes g_view (FrameSpec::shaft_view_attenuation): the value
// of the slice shaders' specialization constant SHAFTS_SPEC_VIEW_ATTENUATION,
// for the same reason as the density's.
#define SHAFTS_VIEW_ATTENUATION_OFF 0u
#define SHAFTS_VIEW_ATTENUATION_ON 1u
#define SHAFTS_SPEC_VIEW_ATTENUATION 1 // its constant_id
// What the slices' vertex shader writes as depth (shafts_slice.vert), the
// value of its specialization constant SHAFTS_SPEC_SLICE_DEPTH: the slab's
// near face, tested against the terrain's depth, or the slab's index, tested
// against the cull mask (passes/shafts_cull.h).
#define SHAFTS_SLICE_DEPTH_NEAR_FACE 0u
#define SHAFTS_SLICE_DEPTH_INDEX 1u
#define SHAFTS_SPEC_SLICE_DEPTH 2 // its constant_id
// Where in its slab each pixel samples a slice (FrameSpec::slice_offsets;
// glsl/shafts_interleave.glsl): the middle of the slab (the paper's), or at a
// per-pixel offset from a fixed 4 x 4 pattern, blurred afterwards
// (passes/shafts_blur.h). The value of the subtract slices' specialization
// constant SHAFTS_SPEC_SLICE_OFFSETS and of ShaftCullPush::slice_offsets.
#define SHAFTS_SLICE_OFFSETS_MIDPOINT 0u
#define SHAFTS_SLICE_OFFSETS_INTERLEAVED 1u
#define SHAFTS_SPEC_SLICE_OFFSETS 3 // its constant_id
// FrameUniforms::shaft_occluder: whether the shaft_occluder_min/max box holds a caster.
#define SHAFTS_OCCLUDER_NONE 0u
#define SHAFTS_OCCLUDER_TERRAIN 1u

// Scattering medium (paper §4, eq. 1-6; coefficients are per metre at sea
// level). engine/core/atmosphere.h's AtmosphereParams::to_gpu fills it.
struct Atmosphere {
  float ground_radius;          // R (m)
  float top_radius;             // the top of the atmosphere, R_top > R (m)
  float rayleigh_scale_height;  // H_r of rho_r(h) = exp(-h / H_r) (m)
  float mie_scale_height;       // H_m of rho_m(h) = exp(-h / H_m) (m)
  vec3 rayleigh_scattering;     // k_r per colour channel (1/m); also the extinction (no absorption)
  float mie_scattering;         // k_m (1/m), grey
  vec3 sun_irradiance;          // I_s per colour channel
  float sun_angular_radius;     // the sun disk's angular radius (rad)
  float mie_extinction;         // k_m plus absorption (1/m): Mie absorbs
  float mie_g;                  // Cornette-Shanks asymmetry g, in (-1, 1)
  float pad_atmosphere0;
  float pad_atmosphere1;
};

// Everything a pass may want to know about the frame, bound as a uniform buffer
// at set 0, binding 0 of every pass.
struct FrameUniforms {
  Atmosphere atmo;
  // World positions are kept relative to the camera (planet-scale coordinates
  // lose float precision otherwise): clip = view_proj * (world - camera_position).
  mat4 view_proj;
  mat4 inv_view_proj;
  vec3 camera_position;  // world position of the camera (m)
  float camera_altitude; // its altitude above the ground sphere (m); may be < 0 (clamp before use)
  vec3 up;               // unit local zenith at the camera (planet centre to camera)
  float pad_up;
  vec3 sun_dir;          // unit vector toward the sun
  float sun_altitude;    // the sun's elevation above the camera's local horizon (rad)
  vec2 output_size;      // the output's width and height (pixels, whole numbers)
  uint projection;       // SHAFTS_PROJECTION_PERSPECTIVE or SHAFTS_PROJECTION_FISHEYE
  float exposure;        // the tone mapper's exposure multiplier (glsl/tonemap.glsl)
  // Shadow map (paper Fig. 1 steps 2-3): camera-relative world -> the sun's
  // orthographic clip space, depth 0 nearest the sun.
  mat4 light_view_proj;
  float terrain_albedo;   // the terrain's Lambertian albedo, in [0, 1]
  float terrain_ambient;  // ambient irradiance on the terrain as a fraction of the direct sun's
  float shadow_texel;     // one shadow-map texel's width in the sun's view (m); 0 without terrain
  uint surface_shadows;   // SHAFTS_SURFACE_SHADOWS_ON: the terrain looks up the shadow map
  // Radiance is stored in the RGBA16F images multiplied by the pre-exposure so
  // that it stays inside fp16's normal range (6.1e-5 .. 65504): without it the
  // dim ground-ward sky (~1e-6 for unit irradiance) is subnormal and loses its
  // digits. Readback divides it out (engine/frame/frame.h, pre_exposure).
  float pre_exposure;
  // With clouds, the reference distance (m) of the clouds' view moments
  // (glsl/cloud_view_moments.glsl): the camera's distance to the cloud box's
  // centre. 0 without clouds.
  float cloud_moments_reference;
  uint sun_disc;          // SHAFTS_SUN_DISC_ON: the sky pass draws the sun's disc (passes/sky.h)
  float pad_exposure1;
  // --- Clouds (paper §4.2, Fig. 1 steps 4a/4b; passes/clouds.h) -------------
  // Set by set_cloud_uniforms (passes/clouds.cpp); all zero in a frame without
  // clouds (cloud_slice_count == 0). "rel" is camera-relative world (m).
  mat4 cloud_rel_to_unit;  // rel -> the volume's unit cube [0,1]^3
  mat4 cloud_box_to_rel;   // unit cube -> rel of the box the slices cover (occupied_unit_box)
  mat4 cloud_sun_view;     // rel -> attenuation buffer (u, v) in [0,1]^2; z = dot(rel, sun)
  mat4 cloud_sun_view_inv; // its inverse
  uvec3 cloud_voxels;          // the density volume's voxel counts along x, y, z
  float cloud_ambient;         // the ambient source a / (4 pi) (1/sr; paper §7)
  vec3 cloud_slice_normal;     // unit slice normal s (the half-angle rule)
  float cloud_d_max;           // d_max = the largest dot(rel, s) of the box (m)
  float cloud_slab_thickness;  // dd, the slabs' thickness along s (m)
  uint cloud_slice_count;      // N, the number of slices (0: no clouds)
  float cloud_slab_light_path; // the sun's path through one slab, dd / dot(sun, s) (m)
  uint cloud_order;            // SHAFTS_CLOUDS_BACK_TO_FRONT or SHAFTS_CLOUDS_FRONT_TO_BACK
  // --- Shafts of light (paper §5, eq. 7; passes/shafts.h) ---------------------
  // Set by set_shaft_uniforms (passes/shafts.cpp); all zero without shafts.
  vec3 shaft_normal;            // unit slice normal n (dot(n, forward) > 0)
  float shaft_spacing;          // the slices' mean spacing along n (m)
  float shaft_rho_r;            // the constant Rayleigh density rho_r of I_v (relative to sea level)
  float shaft_rho_m;            // the constant Mie density rho_m of I_v (relative to sea level)
  uint pad_density;             // (the density mode is a specialization constant: SHAFTS_DENSITY_*)
  uint pad_view_attenuation;    // (so is g_view's: SHAFTS_SPEC_VIEW_ATTENUATION)
  vec3 shaft_occluder_min;      // the terrain's box, camera-relative (m): one corner
  uint shaft_occluder;          // SHAFTS_OCCLUDER_TERRAIN when the box holds the terrain
  vec3 shaft_occluder_max;      // its other corner (m)
  float pad_occluder;
  // --- The camera's scattering volume (passes/scatter_volume.h) -------------
  float scatter_volume_far;     // the distance its last depth slice lies at (m)
  float pad_scatter0;
  float pad_scatter1;
  float pad_scatter2;
};

// The per-slice push constants of the shafts' slice passes (paper §5;
// passes/shafts.cpp, draw_slices; glsl/shafts_slice.glsl): the slice's polygon
// in normalised device coordinates (the plane clipped to the shielded bound
// and the view frustum on the CPU, drawn as a triangle fan) and the plane's
// distance along the slice normal. std430: 112 bytes of the 128 every device has.
#define SHAFTS_MAX_SLICE_VERTICES 12
struct SlicePush {
  vec2 polygon[SHAFTS_MAX_SLICE_VERTICES];  // NDC of the fan's vertices; vertex_count of them used
  float plane_distance;  // D_k = dot(rel, n) of the slice plane (m)
  uint vertex_count;     // 3 .. SHAFTS_MAX_SLICE_VERTICES
  float thickness;       // dD_k, the thickness of the slice's slab along n (m)
  uint slice_index;      // k (ShaftSlicing: slab 0 nearest), the cull mask's depth
};

// The shaft slices' cull mask (passes/shafts_cull.h): per tile of
// SHAFTS_CULL_TILE^2 pixels the slabs that may hold shadow, then per pixel a
// depth-stencil mask the slices are tested against. Slab k of the subtract
// methods lies between D = bound_min + k slab and bound_min + (k + 1) slab.
#define SHAFTS_CULL_TILE 8
// Texels of the shadow map reduced into one texel of its first min map (and
// first-min-map texels into one of the second).
#define SHAFTS_CULL_MIN_BLOCK 8
// The slices' depth in the mask: slab k at (k + 0.5) / SHAFTS_CULL_DEPTH_SCALE.
#define SHAFTS_CULL_DEPTH_SCALE 65536.0
// std430.
struct ShaftCullPush {
  float bound_min;    // D of slab 0's near face (m)
  float slab;         // every slab's thickness dD (m)
  uint slice_count;   // n
  uint stencil_step;  // q: the stencil holds the first slab's k / q (at most 255)
  uint slice_offsets; // SHAFTS_SLICE_OFFSETS_*: where the slices sample their slab
};

// The push constants of the shafts' depth-aware blur (passes/shafts_blur.h,
// glsl/shafts_blur.comp). std430.
struct ShaftBlurPush {
  int axis_x, axis_y;  // (1, 0) for the horizontal pass, (0, 1) for the vertical
};

// The push constants of the reference ray march (passes/raymarch.cpp,
// glsl/raymarch.comp). std430.
struct RaymarchPush {
  uint steps;      // midpoint steps across the interval where shadows are possible
  uint sun_steps;  // steps toward the sun through the cloud box (clouds only)
};

// The push constants of the froxel method's passes (passes/froxel.h,
// glsl/froxel.glsl): the grid's nodes across the screen and its cells in
// depth, the distance of its last node, and the samples per cell. std430.
struct FroxelPush {
  uint width, height;  // nodes across x and y (the screen's edges are nodes)
  uint depth;          // cells along each ray (depth + 1 nodes)
  uint samples;        // midpoint samples per cell
  float far;           // distance of the last node (m)
};

// The push constants of the epipolar method's passes (passes/epipolar.h,
// glsl/epipolar.glsl): lines through the sun's screen point and samples along
// each, every initial_step-th sample ray-marched (and those at depth
// discontinuities), steps per march, the farthest point a shadow can reach,
// and the relative depth difference that counts as a discontinuity. std430.
struct EpipolarPush {
  uint lines, samples;    // epipolar lines, samples along each
  uint initial_step;      // samples between two initial ray-marched ones
  uint steps;             // midpoint steps of each march
  float far;              // beyond this distance nothing is shadowed (m)
  float depth_threshold;  // |t_a - t_b| > depth_threshold min(t_a, t_b): a discontinuity
  uint tree_entries;      // entries of each min/max tree's row (a power of 2); 0: no trees
  float tree_spacing;     // shadow-map texels per entry, the block min/max map's block side
};

// The push constants of the shadow-map pass (passes/shadow_map.cpp,
// glsl/shadow_map.vert): its fit, anchored to the scene rather than to the
// camera (engine/scene/shadow_fit.h), so the map is kept across camera moves. std430.
struct ShadowMapPush {
  mat4 light_from_anchor;  // (world - anchor) -> the sun's clip space
  vec3 anchor;             // world (m)
  float pad_shadow_map;
};


// The camera's scattering volume (passes/scatter_volume.h,
// glsl/scatter_volume.glsl): texels across x and y of the screen, depth
// slices, and integration steps between two slices.
#define SHAFTS_SCATTER_VOLUME_WIDTH 64
#define SHAFTS_SCATTER_VOLUME_HEIGHT 64
#define SHAFTS_SCATTER_VOLUME_DEPTH 32
#define SHAFTS_SCATTER_VOLUME_SUBSTEPS 2

// The workgroup of every compute pass: SHAFTS_LOCAL_SIZE x SHAFTS_LOCAL_SIZE
// threads, one per texel (engine/vk/pass_builder.h: dispatch_threads).
#define SHAFTS_LOCAL_SIZE 8

// g_sun table (paper §4.1: "pre-computed and stored in a two-dimensional
// texture with the height and the sun altitude"): see glsl/gsun_table.glsl.
#define SHAFTS_GSUN_WIDTH 256   // sun elevation above the local horizon
#define SHAFTS_GSUN_HEIGHT 128  // altitude
// Sky dome table (paper §4.1, Fig. 1 step 1): see glsl/sky_dome.glsl.
#define SHAFTS_DOME_WIDTH 128   // azimuth from the sun's vertical plane, 0..pi
#define SHAFTS_DOME_HEIGHT 256  // view elevation, split at the camera's horizon
// The dome's integrals are stored times this, for the same fp16 reason as the
// pre-exposure: the shortest ground-ward rays integrate to ~5e-5.
#define SHAFTS_DOME_SCALE 1024.0

#ifdef __cplusplus
// The offsets std140 (uniforms) and std430 (push constants) give the members.
static_assert(sizeof(Atmosphere) == 64);
static_assert(offsetof(Atmosphere, rayleigh_scattering) == 16);
static_assert(offsetof(Atmosphere, mie_scattering) == 28);
static_assert(offsetof(Atmosphere, sun_irradiance) == 32);
static_assert(offsetof(Atmosphere, sun_angular_radius) == 44);
static_assert(offsetof(Atmosphere, mie_extinction) == 48);
static_assert(offsetof(Atmosphere, mie_g) == 52);
static_assert(offsetof(FrameUniforms, view_proj) == 64);
static_assert(offsetof(FrameUniforms, inv_view_proj) == 128);
static_assert(offsetof(FrameUniforms, camera_position) == 192);
static_assert(offsetof(FrameUniforms, camera_altitude) == 204);
static_assert(offsetof(FrameUniforms, up) == 208);
static_assert(offsetof(FrameUniforms, sun_dir) == 224);
static_assert(offsetof(FrameUniforms, sun_altitude) == 236);
static_assert(offsetof(FrameUniforms, output_size) == 240);
static_assert(offsetof(FrameUniforms, projection) == 248);
static_assert(offsetof(FrameUniforms, exposure) == 252);
static_assert(offsetof(FrameUniforms, light_view_proj) == 256);
static_assert(offsetof(FrameUniforms, terrain_albedo) == 320);
static_assert(offsetof(FrameUniforms, surface_shadows) == 332);
static_assert(offsetof(FrameUniforms, pre_exposure) == 336);
static_assert(offsetof(FrameUniforms, cloud_moments_reference) == 340);
static_assert(offsetof(FrameUniforms, cloud_rel_to_unit) == 352);
static_assert(offsetof(FrameUniforms, cloud_sun_view_inv) == 544);
static_assert(offsetof(FrameUniforms, cloud_voxels) == 608);
static_assert(offsetof(FrameUniforms, cloud_ambient) == 620);
static_assert(offsetof(FrameUniforms, cloud_slice_normal) == 624);
static_assert(offsetof(FrameUniforms, cloud_d_max) == 636);
static_assert(offsetof(FrameUniforms, cloud_slab_thickness) == 640);
static_assert(offsetof(FrameUniforms, cloud_order) == 652);
static_assert(offsetof(FrameUniforms, shaft_normal) == 656);
static_assert(offsetof(FrameUniforms, shaft_spacing) == 668);
static_assert(offsetof(FrameUniforms, shaft_rho_r) == 672);
static_assert(offsetof(FrameUniforms, pad_view_attenuation) == 684);
static_assert(offsetof(FrameUniforms, shaft_occluder_min) == 688);
static_assert(offsetof(FrameUniforms, shaft_occluder) == 700);
static_assert(offsetof(FrameUniforms, shaft_occluder_max) == 704);
static_assert(offsetof(FrameUniforms, scatter_volume_far) == 720);
static_assert(sizeof(FrameUniforms) == 736);
static_assert(sizeof(SlicePush) == 112);  // std430: vec2 stride 8
static_assert(offsetof(SlicePush, plane_distance) == 96);
static_assert(offsetof(SlicePush, thickness) == 104);
static_assert(sizeof(RaymarchPush) == 8);
static_assert(sizeof(ShaftCullPush) == 20);
static_assert(sizeof(ShaftBlurPush) == 8);
static_assert(sizeof(FroxelPush) == 20);
static_assert(sizeof(EpipolarPush) == 32);
static_assert(sizeof(ShadowMapPush) == 80);
static_assert(offsetof(ShadowMapPush, anchor) == 64);
}  // namespace shafts::gpu
#endif
#endif  // SHAFTS_SHARED_TYPES_H
