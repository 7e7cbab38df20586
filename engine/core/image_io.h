// Image files: the renderer's outputs and the tests' inputs.
//
// - EXR is the measurement output: half-float RGBA, linear radiance exactly as
//   rendered (no exposure, no clamping); half rounding is the only change.
// - PNG is the viewing output: exposure, the ACES filmic curve (Narkowicz 2015 fit),
//   the sRGB OETF, 8 bits. glsl/tonemap.glsl computes the same function on the GPU.
//
// Every write is atomic: the file is encoded in memory, written to a uniquely named
// temporary file in the target's directory, flushed to disk, closed and renamed over
// the target. So a reader never sees a half-written image, and a failed write leaves
// an existing target untouched and no temporary behind. Every failure throws
// std::runtime_error with one line naming the function, the path and the reason.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace shafts {

// Linear float image, row-major, top row first, 4 floats (R, G, B, A) per pixel.
struct ImageRGBA32F {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<float> rgba;  // width * height * 4
};

// 8-bit image, row-major, top row first, 4 bytes (R, G, B, A) per pixel.
struct ImageRGBA8 {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4
};

// IEEE 754 binary16 <-> float, via Imath::half: round to nearest even, overflow (>= 65520)
// to +-Inf, NaN stays NaN. `float_to_half_rounded(x)` is the value an EXR read gives back.
uint16_t float_to_half(float value);
float half_to_float(uint16_t bits);
float float_to_half_rounded(float value);

// --- Tonemap (CPU reference; glsl/tonemap.glsl must compute the same in float) ---

// ACES filmic fit by Narkowicz (2015), "ACES Filmic Tone Mapping Curve":
// x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14), clamped to [0, 1]. Applied per channel.
// Monotone increasing on x >= 0, 0 at 0, reaches 1 at x ~= 7.24.
float aces_narkowicz(float x);

// The exact sRGB OETF (IEC 61966-2-1): 12.92 c below 0.0031308, else 1.055 c^(1/2.4) - 0.055.
// Input clamped to [0, 1].
float srgb_oetf(float linear);

// One channel, linear radiance -> 0..1 sRGB-encoded value before 8-bit rounding:
// x = value * exposure; NaN and x <= 0 give 0; +Inf and anything >= 64 give 1 (the curve
// is already 1 there, so this only keeps Inf and huge values from making Inf/Inf = NaN).
float tonemap_channel(float value, float exposure);
std::array<float, 3> tonemap_to_srgb(float r, float g, float b, float exposure);

// The 8-bit codes a PNG gets: round to nearest of 255 * tonemap_to_srgb. Defined for every
// input (NaN/negative -> 0, +Inf -> 255); alpha is not tonemapped, PNGs get 255.
std::array<uint8_t, 3> tonemap_to_srgb8(float r, float g, float b, float exposure);

// --- Files ---

// Half-float RGBA EXR (ZIP, lossless), values as given.
void write_exr(const std::filesystem::path& path, const ImageRGBA32F& image);
// Any EXR with R, G, B (missing channels read as 0, missing A as 1) as float RGBA.
ImageRGBA32F read_exr(const std::filesystem::path& path);

// Tonemapped 8-bit sRGB RGBA PNG (tonemap_to_srgb8 per pixel, alpha 255).
void write_png(const std::filesystem::path& path, const ImageRGBA32F& image, float exposure);
// Already-encoded RGBA8 bytes (e.g. a GPU output pass), width * height * 4 of them, written
// as they are, tagged sRGB.
void write_png_rgba8(const std::filesystem::path& path, uint32_t width, uint32_t height,
                     std::span<const uint8_t> rgba);
// Any PNG, converted by libpng to 8-bit RGBA.
ImageRGBA8 read_png(const std::filesystem::path& path);

// The atomic write underneath: `bytes` become the file at `path` or nothing changes.
// `what` names the caller in the error message ("write_png", ...).
void write_file_atomically(const std::filesystem::path& path, std::span<const uint8_t> bytes,
                           const char* what);

}  // namespace shafts
