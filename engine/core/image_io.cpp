#include "engine/core/image_io.h"

#include <Imath/half.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfRgba.h>
#include <OpenEXR/ImfRgbaFile.h>
#include <fcntl.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <random>
#include <stdexcept>
#include <string>

#include "engine/core/text.h"

namespace shafts {

namespace {

[[noreturn]] void throw_image_error(const char* what, const std::filesystem::path& path,
                                    const std::string& reason) {
  throw std::runtime_error(std::string(what) + ": \"" + path.string() + "\": " + one_line(reason));
}

std::string errno_text(int err) { return std::strerror(err); }

// Pixel counts are checked once here so later `width * height * 4` cannot overflow, and
// both libraries (which take int dimensions) get values they accept.
size_t checked_value_count(uint32_t width, uint32_t height, const char* what,
                           const std::filesystem::path& path) {
  if (width == 0 || height == 0) {
    throw_image_error(what, path,
                      "empty image (" + std::to_string(width) + "x" + std::to_string(height) + ")");
  }
  if (width > uint32_t(INT_MAX) / 4 || height > uint32_t(INT_MAX) ||
      size_t(width) * size_t(height) > SIZE_MAX / 16) {
    throw_image_error(
        what, path,
        "image too large (" + std::to_string(width) + "x" + std::to_string(height) + ")");
  }
  return size_t(width) * size_t(height) * 4;
}

void check_float_image(const ImageRGBA32F& image, const char* what,
                       const std::filesystem::path& path) {
  const size_t expected = checked_value_count(image.width, image.height, what, path);
  if (image.rgba.size() != expected) {
    throw_image_error(what, path,
                      "rgba has " + std::to_string(image.rgba.size()) + " floats, " +
                          std::to_string(image.width) + "x" + std::to_string(image.height) +
                          " RGBA needs " + std::to_string(expected));
  }
}

// A unique temporary name beside the target, so the final rename stays within one
// file system (rename is atomic only there). Dot-prefixed so globs like *.png skip it.
std::filesystem::path temporary_name_for(const std::filesystem::path& target) {
  static std::atomic<uint64_t> counter{0};
  static const uint64_t salt = std::random_device{}();
  const uint64_t n = counter.fetch_add(1) ^ (salt << 16);
  char suffix[64];
  std::snprintf(suffix, sizeof suffix, ".tmp.%ld.%016llx", long(getpid()),
                static_cast<unsigned long long>(n));
  // Shortened so that a target name near the 255-byte limit still has a valid temporary.
  const std::string stem = target.filename().string().substr(0, 180);
  return target.parent_path() / ("." + stem + suffix);
}

// An Imf::OStream into memory: the whole EXR is encoded before any file is touched, so
// encoder failures cannot leave partial files, and I/O errors are handled in one place
// (OpenEXR's own file streams report some errors only from destructors, which swallow them).
class MemoryOStream final : public Imf::OStream {
 public:
  MemoryOStream() : Imf::OStream("<memory>") {}

  void write(const char c[], int n) override {
    if (n <= 0) return;
    const size_t end = position_ + size_t(n);
    if (end > bytes.size()) bytes.resize(end);
    std::memcpy(bytes.data() + position_, c, size_t(n));
    position_ = end;
  }
  uint64_t tellp() override { return position_; }
  void seekp(uint64_t pos) override { position_ = size_t(pos); }

  std::vector<uint8_t> bytes;

 private:
  size_t position_ = 0;
};

std::vector<uint8_t> encode_png_rgba8(uint32_t width, uint32_t height, const uint8_t* rgba,
                                      const char* what, const std::filesystem::path& path) {
  // The simplified libpng API reports errors through png_image::message instead of
  // longjmp, which would skip C++ destructors. 8-bit non-linear RGBA is written as is,
  // with an sRGB chunk.
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = width;
  image.height = height;
  image.format = PNG_FORMAT_RGBA;
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(image);
  std::vector<uint8_t> png(size);
  for (int attempt = 0; attempt < 2; ++attempt) {
    png_alloc_size_t capacity = png.size();
    size = capacity;
    const int ok = png_image_write_to_memory(&image, png.data(), &size, 0, rgba, 0, nullptr);
    if (ok) {
      png.resize(size);
      return png;
    }
    // A grown `size` means only the buffer was too small (the bound is meant to prevent
    // that, but zlib builds may differ): retry once with the size libpng asked for.
    const std::string message = image.message;
    png_image_free(&image);
    if (size <= capacity) throw_image_error(what, path, "libpng: " + message);
    png.resize(size);
    image = png_image{};
    image.version = PNG_IMAGE_VERSION;
    image.width = width;
    image.height = height;
    image.format = PNG_FORMAT_RGBA;
  }
  throw_image_error(what, path, "libpng: encoded size keeps growing");
}

}  // namespace

// --- half ---

uint16_t float_to_half(float value) { return Imath::half(value).bits(); }

float half_to_float(uint16_t bits) {
  Imath::half h;
  h.setBits(bits);
  return float(h);
}

float float_to_half_rounded(float value) { return float(Imath::half(value)); }

// --- tonemap (keep in step with glsl/tonemap.glsl) ---

float aces_narkowicz(float x) {
  // The denominator 2.43 x^2 + 0.59 x + 0.14 has no real root, so this never divides by 0.
  const float a = 2.51f, b = 0.03f, c = 2.43f, d = 0.59f, e = 0.14f;
  const float y = (x * (a * x + b)) / (x * (c * x + d) + e);
  return std::clamp(y, 0.0f, 1.0f);
}

float srgb_oetf(float linear) {
  if (!(linear > 0.0f)) return 0.0f;  // also NaN
  if (linear >= 1.0f) return 1.0f;    // 1.055f - 0.055f is not exactly 1 in float
  if (linear <= 0.0031308f) return 12.92f * linear;
  // 1 / 2.4 written out, as in glsl/tonemap.glsl, so both round the exponent alike.
  return 1.055f * std::pow(linear, 0.41666666666666667f) - 0.055f;
}

float tonemap_channel(float value, float exposure) {
  float x = value * exposure;
  if (!(x > 0.0f)) return 0.0f;  // NaN, negative, zero (and 0 * Inf)
  // The curve is 1 from x ~= 7.24 on; capping keeps x * x finite for huge x and +Inf.
  x = std::min(x, 64.0f);
  return srgb_oetf(aces_narkowicz(x));
}

std::array<float, 3> tonemap_to_srgb(float r, float g, float b, float exposure) {
  return {tonemap_channel(r, exposure), tonemap_channel(g, exposure), tonemap_channel(b, exposure)};
}

std::array<uint8_t, 3> tonemap_to_srgb8(float r, float g, float b, float exposure) {
  const std::array<float, 3> v = tonemap_to_srgb(r, g, b, exposure);
  // v is in [0, 1], so v * 255 + 0.5 is in [0.5, 255.5] and truncation rounds to nearest.
  return {uint8_t(v[0] * 255.0f + 0.5f), uint8_t(v[1] * 255.0f + 0.5f),
          uint8_t(v[2] * 255.0f + 0.5f)};
}

// --- atomic write ---

void write_file_atomically(const std::filesystem::path& path, std::span<const uint8_t> bytes,
                           const char* what) {
  if (path.empty() || !path.has_filename()) throw_image_error(what, path, "not a file path");

  std::filesystem::path temporary;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temporary = temporary_name_for(path);
    // O_EXCL: never reuse (or follow a link to) someone else's file. Mode 0666 lets the
    // umask decide, as for any ordinarily created file (mkstemp would force 0600).
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) {
      const int err = errno;
      throw_image_error(what, path, "cannot create temporary file: " + errno_text(err));
    }
  }
  if (fd < 0) throw_image_error(what, path, "cannot create a unique temporary file");

  auto fail = [&](const std::string& reason) {
    if (fd >= 0) ::close(fd);
    ::unlink(temporary.c_str());
    throw_image_error(what, path, reason);
  };

  size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed: " + errno_text(errno));
    }
    written += size_t(n);
  }
  // fsync before rename: otherwise a crash can leave the new name pointing at an empty file.
  if (::fsync(fd) != 0) fail("fsync failed: " + errno_text(errno));
  const int close_result = ::close(fd);
  fd = -1;
  if (close_result != 0) fail("close failed: " + errno_text(errno));
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    fail("cannot rename temporary file over it: " + errno_text(errno));
  }
}

// --- EXR ---

void write_exr(const std::filesystem::path& path, const ImageRGBA32F& image) {
  check_float_image(image, "write_exr", path);
  std::vector<uint8_t> encoded;
  try {
    const size_t pixel_count = size_t(image.width) * image.height;
    std::vector<Imf::Rgba> pixels(pixel_count);
    for (size_t i = 0; i < pixel_count; ++i) {
      const float* p = &image.rgba[i * 4];
      pixels[i] =
          Imf::Rgba(Imath::half(p[0]), Imath::half(p[1]), Imath::half(p[2]), Imath::half(p[3]));
    }
    // INCREASING_Y: EXR's y grows downward, so the first scan line is the top row.
    Imf::Header header(int(image.width), int(image.height), 1.0f, Imath::V2f(0, 0), 1.0f,
                       Imf::INCREASING_Y, Imf::ZIP_COMPRESSION);
    MemoryOStream stream;
    {
      Imf::RgbaOutputFile file(stream, header, Imf::WRITE_RGBA);
      file.setFrameBuffer(pixels.data(), 1, image.width);
      file.writePixels(int(image.height));
    }  // the destructor writes the line offset table
    encoded = std::move(stream.bytes);
  } catch (const std::exception& e) {
    throw_image_error("write_exr", path, std::string("OpenEXR: ") + e.what());
  }
  write_file_atomically(path, encoded, "write_exr");
}

ImageRGBA32F read_exr(const std::filesystem::path& path) {
  try {
    Imf::RgbaInputFile file(path.c_str());
    const Imath::Box2i window = file.dataWindow();
    const int64_t width = int64_t(window.max.x) - window.min.x + 1;
    const int64_t height = int64_t(window.max.y) - window.min.y + 1;
    if (width <= 0 || height <= 0 || width > INT_MAX / 4 || height > INT_MAX) {
      throw_image_error("read_exr", path, "invalid data window");
    }
    std::vector<Imf::Rgba> pixels(size_t(width) * size_t(height));
    // OpenEXR addresses the frame buffer by absolute (x, y): shift the base by the origin.
    const ptrdiff_t origin = ptrdiff_t(window.min.x) + ptrdiff_t(window.min.y) * width;
    file.setFrameBuffer(pixels.data() - origin, 1, size_t(width));
    file.readPixels(window.min.y, window.max.y);

    ImageRGBA32F image;
    image.width = uint32_t(width);
    image.height = uint32_t(height);
    image.rgba.resize(pixels.size() * 4);
    for (size_t i = 0; i < pixels.size(); ++i) {
      image.rgba[i * 4 + 0] = float(pixels[i].r);
      image.rgba[i * 4 + 1] = float(pixels[i].g);
      image.rgba[i * 4 + 2] = float(pixels[i].b);
      image.rgba[i * 4 + 3] = float(pixels[i].a);
    }
    return image;
  } catch (const std::runtime_error&) {
    throw;  // ours, already one line with the path (Iex::BaseExc is not a runtime_error)
  } catch (const std::exception& e) {
    throw_image_error("read_exr", path, std::string("OpenEXR: ") + e.what());
  }
}

// --- PNG ---

void write_png(const std::filesystem::path& path, const ImageRGBA32F& image, float exposure) {
  check_float_image(image, "write_png", path);
  const size_t pixel_count = size_t(image.width) * image.height;
  std::vector<uint8_t> rgba8(pixel_count * 4);
  for (size_t i = 0; i < pixel_count; ++i) {
    const float* p = &image.rgba[i * 4];
    const std::array<uint8_t, 3> c = tonemap_to_srgb8(p[0], p[1], p[2], exposure);
    rgba8[i * 4 + 0] = c[0];
    rgba8[i * 4 + 1] = c[1];
    rgba8[i * 4 + 2] = c[2];
    rgba8[i * 4 + 3] = 255;
  }
  write_file_atomically(
      path, encode_png_rgba8(image.width, image.height, rgba8.data(), "write_png", path),
      "write_png");
}

void write_png_rgba8(const std::filesystem::path& path, uint32_t width, uint32_t height,
                     std::span<const uint8_t> rgba) {
  const size_t expected = checked_value_count(width, height, "write_png_rgba8", path);
  if (rgba.size() != expected) {
    throw_image_error("write_png_rgba8", path,
                      "got " + std::to_string(rgba.size()) + " bytes, " + std::to_string(width) +
                          "x" + std::to_string(height) + " RGBA8 needs " +
                          std::to_string(expected));
  }
  write_file_atomically(path, encode_png_rgba8(width, height, rgba.data(), "write_png_rgba8", path),
                        "write_png_rgba8");
}

ImageRGBA8 read_png(const std::filesystem::path& path) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    const std::string message = image.message;
    png_image_free(&image);
    throw_image_error("read_png", path, "libpng: " + message);
  }
  image.format = PNG_FORMAT_RGBA;
  ImageRGBA8 result;
  result.width = image.width;
  result.height = image.height;
  result.rgba.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, result.rgba.data(), 0, nullptr)) {
    const std::string message = image.message;
    png_image_free(&image);
    throw_image_error("read_png", path, "libpng: " + message);
  }
  return result;
}

}  // namespace shafts
