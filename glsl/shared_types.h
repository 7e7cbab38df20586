// Types and constants shared by C++ and GLSL. Included by both: in C++ through
// engine code (namespace shafts::gpu), in GLSL with GL_GOOGLE_include_directive.
// Only vec4/mat4-sized members, so std140 and C++ layouts agree without padding
// rules. Units: metres, radians, +Y up, ground at y = 0, planet centre at
// (0, -ground_radius, 0).
#ifdef __cplusplus
#pragma once
#include <glm/glm.hpp>
#include <cstdint>
namespace shafts::gpu {
using vec2 = glm::vec2;
using vec4 = glm::vec4;
using ivec4 = glm::ivec4;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;
using uint = uint32_t;
#endif

// Scattering medium (paper §4, eq. 1-6; coefficients are per metre at sea level).
struct Atmosphere {
  vec4 radii;     // x ground radius R, y top radius, z Rayleigh scale height, w Mie scale height
  vec4 rayleigh;  // rgb Rayleigh scattering k_r (= extinction; no absorption), a unused
  vec4 mie;       // x Mie scattering k_m, y Mie extinction (Mie absorbs), z g, w unused
  vec4 sun;       // rgb sun irradiance I_s, a sun angular radius (rad)
};

// Everything a pass may want to know about the frame, bound as a uniform buffer
// at set 0, binding 0 of every pass.
struct FrameUniforms {
  Atmosphere atmo;
  // World positions are kept relative to the camera (planet-scale coordinates
  // lose float precision otherwise): clip = view_proj * (world - camera.xyz).
  mat4 view_proj;
  mat4 inv_view_proj;
  vec4 camera;     // xyz world position (m), w altitude above the ground sphere (m)
  vec4 up;         // xyz local zenith at the camera (planet centre to camera), w unused
  vec4 sun_dir;    // xyz unit vector toward the sun, w sun altitude (rad)
  vec4 output_;    // x width, y height, z projection (0 perspective, 1 fisheye), w exposure
  // Shadow map (paper Fig. 1 steps 2-3): camera-relative world -> the sun's
  // orthographic clip space, depth 0 nearest the sun.
  mat4 light_view_proj;
  vec4 terrain;    // x albedo, y ambient irradiance fraction, z shadow texel (m), w 1: surface shadows on
  // x: pre-exposure. Radiance is stored in the RGBA16F images multiplied by it
  // so that it stays inside fp16's normal range (6.1e-5 .. 65504): without it
  // the dim ground-ward sky (~1e-6 for unit irradiance) is subnormal and
  // loses its digits. Readback divides it out. y: with clouds, the reference
  // distance (m) of the clouds' view moments (glsl/cloud_view_moments.glsl).
  // zw: free (documented where used).
  vec4 params;
  // --- Clouds (paper §4.2, Fig. 1 steps 4a/4b; passes/clouds.h) -------------
  // Set by set_cloud_uniforms (passes/clouds.cpp); all zero in a frame without
  // clouds (cloud_steps.y == 0). "rel" is camera-relative world (m).
  mat4 cloud_rel_to_unit;  // rel -> the volume's unit cube [0,1]^3
  mat4 cloud_box_to_rel;   // unit cube -> rel of the box the slices cover (occupied_unit_box)
  mat4 cloud_sun_view;     // rel -> attenuation buffer (u, v) in [0,1]^2; z = dot(rel, sun)
  mat4 cloud_sun_view_inv; // its inverse
  vec4 cloud_volume;       // xyz voxel dims, w ambient source a / (4 pi) (1/sr)
  vec4 cloud_slicing;      // xyz unit slice normal s, w d_max = largest dot(rel, s) of the box
  vec4 cloud_steps;        // x slab thickness dd along s (m), y slice count N, z light path
                           // per slab dd / dot(sun, s) (m), w +1 back-to-front, -1 front-to-back
  // --- Shafts of light (paper §5, eq. 7; passes/shafts.h) ---------------------
  // Set by set_shaft_uniforms (passes/shafts.cpp); all zero without shafts.
  vec4 shaft_plane;         // xyz unit slice normal n (dot(n, forward) > 0), w mean spacing (m)
  vec4 shaft_medium;        // x, y: the constant densities rho_r, rho_m of I_v; z 1: I_v at
                            // the real (local) density; w 1: I_v includes g_view
  vec4 shaft_occluder_min;  // xyz: the terrain's box, camera-relative (m); w 1 with terrain
  vec4 shaft_occluder_max;  // xyz: its other corner; w unused
};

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

#define SHAFTS_PROJECTION_PERSPECTIVE 0
#define SHAFTS_PROJECTION_FISHEYE 1

#ifdef __cplusplus
}  // namespace shafts::gpu
#endif
