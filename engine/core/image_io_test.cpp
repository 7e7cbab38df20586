#include "engine/core/image_io.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>

namespace shafts {
namespace {

namespace fs = std::filesystem;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Every test gets its own directory (ctest runs tests as parallel processes) and
// removes it afterwards.
class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device random;
    dir_ = fs::temp_directory_path() /
           ("shafts_image_io_test_" + std::to_string(getpid()) + "_" + std::to_string(random()));
    ASSERT_TRUE(fs::create_directory(dir_)) << dir_;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  // Names of everything in the test directory: shows leftover temporaries.
  std::vector<std::string> directory_entries() const {
    std::vector<std::string> names;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path dir_;
};

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

ImageRGBA32F image_from_values(uint32_t width, uint32_t height, const std::vector<float>& values) {
  ImageRGBA32F image{width, height, std::vector<float>(size_t(width) * height * 4)};
  for (size_t i = 0; i < image.rgba.size(); ++i) image.rgba[i] = values[i % values.size()];
  return image;
}

ImageRGBA32F noise_image(uint32_t width, uint32_t height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(0.0f, 100.0f);
  ImageRGBA32F image{width, height, std::vector<float>(size_t(width) * height * 4)};
  for (float& v : image.rgba) v = dist(rng);
  return image;
}

bool same_bits(float a, float b) {
  return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b);
}

// --- half ---

TEST_F(ImageIo, HalfHelpersRoundToNearestEven) {
  EXPECT_EQ(float_to_half(0.0f), 0x0000);
  EXPECT_EQ(float_to_half(1.0f), 0x3C00);
  EXPECT_EQ(float_to_half(-2.0f), 0xC000);
  EXPECT_EQ(float_to_half(65504.0f), 0x7BFF);             // largest finite half
  EXPECT_EQ(float_to_half(65519.0f), 0x7BFF);             // still rounds down
  EXPECT_EQ(float_to_half(65520.0f), 0x7C00);             // rounds to +Inf
  EXPECT_EQ(float_to_half(1.0f + 0x1p-11f), 0x3C00);      // tie -> even
  EXPECT_EQ(float_to_half(1.0f + 3 * 0x1p-11f), 0x3C02);  // tie -> even
  EXPECT_EQ(float_to_half(0x1p-24f), 0x0001);             // smallest subnormal
  EXPECT_EQ(half_to_float(0x7BFF), 65504.0f);
  EXPECT_EQ(half_to_float(0x0001), 0x1p-24f);
  EXPECT_TRUE(std::isnan(half_to_float(float_to_half(kNaN))));
  for (uint32_t bits = 0; bits < 0x10000; ++bits) {
    const float f = half_to_float(uint16_t(bits));
    if (std::isnan(f)) continue;
    ASSERT_EQ(float_to_half(f), bits) << "half bits " << bits;
  }
}

// --- EXR ---

TEST_F(ImageIo, ExrRoundTripChangesOnlyHalfRounding) {
  // Distinct values per pixel and channel, so a transposed or flipped read shows too.
  const std::vector<float> special = {
      0.0f,     -0.0f,    1e-8f,           6e-8f,    1e-7f,  6.1e-5f, 1e-4f,      0.1f,
      1.0f / 3, 1.0f,     1.0f + 0x1p-11f, 3.14159f, 100.0f, 1e4f,    12345.678f, 32768.0f,
      65504.0f, 65519.0f, -2.5f,           -1e4f,    0.5f,   2.0f,    7.0f,       1e-3f};
  ImageRGBA32F image = noise_image(7, 5, 1);  // odd, non-square
  std::copy(special.begin(), special.end(), image.rgba.begin());
  const fs::path path = dir_ / "round_trip.exr";
  write_exr(path, image);
  const ImageRGBA32F back = read_exr(path);

  ASSERT_EQ(back.width, image.width);
  ASSERT_EQ(back.height, image.height);
  ASSERT_EQ(back.rgba.size(), image.rgba.size());
  for (size_t i = 0; i < image.rgba.size(); ++i) {
    const float original = image.rgba[i];
    ASSERT_TRUE(same_bits(back.rgba[i], float_to_half_rounded(original)))
        << "value " << i << ": wrote " << original << ", read " << back.rgba[i];
    // Half rounding is at most half an ulp: 2^-11 relative for normal halves.
    if (std::fabs(original) >= 0x1p-14f && std::fabs(original) <= 65504.0f) {
      ASSERT_LE(std::fabs(back.rgba[i] - original), std::fabs(original) * 0x1p-11f) << i;
    }
  }
  // Values a half holds exactly come back exactly.
  EXPECT_EQ(back.rgba[0], 0.0f);
  EXPECT_TRUE(std::signbit(back.rgba[1]));
  EXPECT_EQ(back.rgba[2], 0.0f);          // below half the smallest subnormal (2^-25): 0
  EXPECT_EQ(back.rgba[4], 2 * 0x1p-24f);  // 1e-7 is subnormal in half: nearest multiple of 2^-24
  EXPECT_EQ(back.rgba[9], 1.0f);
  EXPECT_EQ(back.rgba[10], 1.0f);  // tie rounds to even
  EXPECT_EQ(back.rgba[13], 1e4f);
  EXPECT_EQ(back.rgba[15], 32768.0f);
  EXPECT_EQ(back.rgba[16], 65504.0f);
  EXPECT_EQ(back.rgba[17], 65504.0f);
  EXPECT_EQ(back.rgba[18], -2.5f);
  EXPECT_EQ(directory_entries(), std::vector<std::string>{"round_trip.exr"});
}

TEST_F(ImageIo, ExrKeepsNanInfAndOverflowUnclamped) {
  // No clamping anywhere: what half cannot hold becomes what half rounding makes of it.
  const ImageRGBA32F image =
      image_from_values(2, 1, {kNaN, kInf, -kInf, 70000.0f, 1e30f, -70000.0f, 0.0f, 1.0f});
  const fs::path path = dir_ / "special.exr";
  write_exr(path, image);
  const ImageRGBA32F back = read_exr(path);
  ASSERT_EQ(back.rgba.size(), 8u);
  EXPECT_TRUE(std::isnan(back.rgba[0]));
  EXPECT_EQ(back.rgba[1], kInf);
  EXPECT_EQ(back.rgba[2], -kInf);
  EXPECT_EQ(back.rgba[3], kInf);
  EXPECT_EQ(back.rgba[4], kInf);
  EXPECT_EQ(back.rgba[5], -kInf);
  EXPECT_EQ(back.rgba[6], 0.0f);
  EXPECT_EQ(back.rgba[7], 1.0f);
}

TEST_F(ImageIo, ExrLargeNoiseRoundTrip) {
  const ImageRGBA32F image = noise_image(256, 128, 2);
  const fs::path path = dir_ / "noise.exr";
  write_exr(path, image);
  const ImageRGBA32F back = read_exr(path);
  ASSERT_EQ(back.rgba.size(), image.rgba.size());
  for (size_t i = 0; i < image.rgba.size(); ++i) {
    ASSERT_TRUE(same_bits(back.rgba[i], float_to_half_rounded(image.rgba[i]))) << i;
  }
}

// --- atomic writes and failures ---

TEST_F(ImageIo, WriteIntoMissingDirectoryThrowsAndCreatesNothing) {
  const ImageRGBA32F image = image_from_values(2, 2, {0.5f});
  const std::vector<uint8_t> bytes(2 * 2 * 4, 128);
  const fs::path missing = dir_ / "missing" / "deeper";
  const fs::path targets[] = {missing / "a.exr", missing / "a.png", missing / "b.png"};
  for (int which = 0; which < 3; ++which) {
    const fs::path& target = targets[which];
    try {
      if (which == 0) write_exr(target, image);
      if (which == 1) write_png(target, image, 1.0f);
      if (which == 2) write_png_rgba8(target, 2, 2, bytes);
      ADD_FAILURE() << "no exception for " << target;
    } catch (const std::runtime_error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(target.string()), std::string::npos) << message;
      EXPECT_NE(message.find("No such file or directory"), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
  EXPECT_TRUE(directory_entries().empty());
}

TEST_F(ImageIo, FailedWriteLeavesExistingFileUnchanged) {
  const fs::path path = dir_ / "existing.exr";
  const std::string old_bytes = "previous contents, not an image\n";
  write_bytes(path, old_bytes);

  // Failure before any file is touched: the image does not match its size.
  ImageRGBA32F bad = image_from_values(4, 4, {1.0f});
  bad.rgba.pop_back();
  EXPECT_THROW(write_exr(path, bad), std::runtime_error);
  EXPECT_THROW(write_png(path, bad, 1.0f), std::runtime_error);
  EXPECT_THROW(write_png_rgba8(path, 4, 4, std::vector<uint8_t>(4 * 4 * 4 - 1)),
               std::runtime_error);
  EXPECT_THROW(write_exr(path, ImageRGBA32F{}), std::runtime_error);  // empty image
  EXPECT_EQ(read_bytes(path), old_bytes);

  // Failure in the middle of writing the temporary file: a file size limit makes write()
  // fail with EFBIG (this works as root too, unlike permissions). Noise does not compress,
  // so the EXR is far larger than the limit.
  const ImageRGBA32F big = noise_image(256, 256, 3);
  std::vector<uint8_t> big_rgba8(256 * 256 * 4);
  std::mt19937 rng(4);
  for (uint8_t& b : big_rgba8) b = uint8_t(rng());
  struct rlimit saved {};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  void (*saved_handler)(int) = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_exr(path, big);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  try {
    write_png_rgba8(path, 256, 256, big_rgba8);
    message += " | no exception from write_png_rgba8";
  } catch (const std::runtime_error&) {
  }
  setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, saved_handler);

  EXPECT_NE(message.find("write failed"), std::string::npos) << message;
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(read_bytes(path), old_bytes);
  EXPECT_EQ(directory_entries(), std::vector<std::string>{"existing.exr"});  // no temporaries
}

TEST_F(ImageIo, RenameFailureRemovesTemporary) {
  // The target is a non-empty directory: everything succeeds up to the rename.
  const fs::path target = dir_ / "is_a_directory.png";
  fs::create_directory(target);
  write_bytes(target / "keep", "x");
  try {
    write_png_rgba8(target, 1, 1, std::vector<uint8_t>{1, 2, 3, 4});
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rename"), std::string::npos) << e.what();
  }
  EXPECT_EQ(directory_entries(), std::vector<std::string>{"is_a_directory.png"});
  EXPECT_EQ(read_bytes(target / "keep"), "x");
}

TEST_F(ImageIo, WriteReplacesExistingFile) {
  const fs::path path = dir_ / "replace.png";
  write_bytes(path, "old");
  write_png_rgba8(path, 1, 1, std::vector<uint8_t>{10, 20, 30, 40});
  const ImageRGBA8 back = read_png(path);
  EXPECT_EQ(back.rgba, (std::vector<uint8_t>{10, 20, 30, 40}));
  EXPECT_EQ(directory_entries(), std::vector<std::string>{"replace.png"});
}

TEST_F(ImageIo, LongFileNameStillWrites) {
  // The temporary's name is longer than the target's; it must still fit NAME_MAX (255).
  const std::string name = std::string(250, 'n') + ".png";
  write_png_rgba8(dir_ / name, 1, 1, std::vector<uint8_t>{1, 2, 3, 4});
  EXPECT_EQ(directory_entries(), std::vector<std::string>{name});
}

TEST_F(ImageIo, ReadingMissingOrBrokenFilesThrows) {
  EXPECT_THROW(read_exr(dir_ / "none.exr"), std::runtime_error);
  EXPECT_THROW(read_png(dir_ / "none.png"), std::runtime_error);
  write_bytes(dir_ / "broken.exr", "not an exr");
  write_bytes(dir_ / "broken.png", "not a png");
  EXPECT_THROW(read_exr(dir_ / "broken.exr"), std::runtime_error);
  EXPECT_THROW(read_png(dir_ / "broken.png"), std::runtime_error);
}

// --- tonemap ---

TEST_F(ImageIo, TonemapZeroIsBlack) {
  EXPECT_EQ(aces_narkowicz(0.0f), 0.0f);
  EXPECT_EQ(tonemap_channel(0.0f, 1.0f), 0.0f);
  EXPECT_EQ(tonemap_to_srgb8(0, 0, 0, 1.0f), (std::array<uint8_t, 3>{0, 0, 0}));
  EXPECT_EQ(tonemap_to_srgb8(5, 5, 5, 0.0f), (std::array<uint8_t, 3>{0, 0, 0}));
}

TEST_F(ImageIo, TonemapKnownValues) {
  // From the closed forms in double precision; none is within 0.1 of a rounding boundary.
  EXPECT_NEAR(aces_narkowicz(1.0f), 2.54 / 3.16, 1e-6);
  EXPECT_EQ(tonemap_to_srgb8(0.1f, 0.18f, 1.0f, 1.0f), (std::array<uint8_t, 3>{99, 141, 232}));
  EXPECT_EQ(tonemap_to_srgb8(0.01f, 0.05f, 2.0f, 1.0f), (std::array<uint8_t, 3>{12, 59, 245}));
  EXPECT_EQ(tonemap_to_srgb8(7.0f, 7.3f, 1e6f, 1.0f), (std::array<uint8_t, 3>{255, 255, 255}));
  // The curve saturates at x ~= 7.2417 (root of 0.08 x^2 - 0.56 x - 0.14).
  EXPECT_LT(aces_narkowicz(7.2f), 1.0f);
  EXPECT_EQ(aces_narkowicz(7.25f), 1.0f);
}

TEST_F(ImageIo, TonemapExposureScalesInput) {
  for (float value : {0.001f, 0.02f, 0.18f, 0.7f, 3.0f}) {
    for (float exposure : {0.25f, 0.5f, 2.0f, 8.0f}) {
      EXPECT_EQ(tonemap_channel(value, exposure), tonemap_channel(value * exposure, 1.0f))
          << value << " x " << exposure;
    }
    EXPECT_LT(tonemap_channel(value, 1.0f), tonemap_channel(value, 2.0f)) << value;
  }
  // Channels are independent.
  const std::array<uint8_t, 3> mixed = tonemap_to_srgb8(0.18f, 1.0f, 0.0f, 2.0f);
  EXPECT_EQ(mixed[0], tonemap_to_srgb8(0.36f, 0, 0, 1.0f)[0]);
  EXPECT_EQ(mixed[1], tonemap_to_srgb8(2.0f, 0, 0, 1.0f)[0]);
  EXPECT_EQ(mixed[2], 0);
}

TEST_F(ImageIo, TonemapIsMonotone) {
  float previous = 0.0f;
  int previous_code = 0;
  // Geometric sweep from 1e-6 to 100 (past saturation).
  for (float x = 1e-6f; x < 100.0f; x *= 1.001f) {
    const float v = tonemap_channel(x, 1.0f);
    const int code = tonemap_to_srgb8(x, 0, 0, 1.0f)[0];
    ASSERT_GE(v, previous) << x;
    ASSERT_GE(code, previous_code) << x;
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(v, 1.0f);
    previous = v;
    previous_code = code;
  }
  EXPECT_EQ(previous, 1.0f);
  EXPECT_EQ(previous_code, 255);
}

TEST_F(ImageIo, SrgbOetfBreakpoints) {
  EXPECT_EQ(srgb_oetf(0.0f), 0.0f);
  EXPECT_EQ(srgb_oetf(1.0f), 1.0f);
  EXPECT_FLOAT_EQ(srgb_oetf(0.001f), 0.01292f);  // linear segment
  // The two branches meet at the breakpoint: 12.92 * 0.0031308 = 0.04045.
  EXPECT_NEAR(srgb_oetf(0.0031308f), 0.04045f, 1e-6f);
  EXPECT_NEAR(srgb_oetf(std::nextafter(0.0031308f, 1.0f)), 0.04045f, 1e-6f);
  EXPECT_NEAR(1.055f * std::pow(0.0031308f, 1.0f / 2.4f) - 0.055f, 0.04045f, 1e-6f);
  EXPECT_NEAR(srgb_oetf(0.5f), 0.735357f, 1e-5f);
  EXPECT_NEAR(srgb_oetf(0.18f), 0.461356f, 1e-5f);
  // Through the whole tonemap: the radiance whose curve value is the OETF breakpoint
  // (x = 0.0087554, inverse of the ACES fit) gives 255 * 0.04045 = 10.31 -> code 10.
  EXPECT_NEAR(aces_narkowicz(0.0087554f), 0.0031308f, 1e-6f);
  EXPECT_EQ(tonemap_to_srgb8(0.0087554f, 0, 0, 1.0f)[0], 10);
  // Out of range input is clamped, NaN is 0.
  EXPECT_EQ(srgb_oetf(-1.0f), 0.0f);
  EXPECT_EQ(srgb_oetf(2.0f), 1.0f);
  EXPECT_EQ(srgb_oetf(kNaN), 0.0f);
}

TEST_F(ImageIo, TonemapNanInfNegativeAreDefined) {
  // NaN, negative, -Inf -> 0; +Inf and huge -> 1 (255); NaN or 0 * Inf exposure -> 0.
  EXPECT_EQ(tonemap_to_srgb8(kNaN, -1.0f, -kInf, 1.0f), (std::array<uint8_t, 3>{0, 0, 0}));
  EXPECT_EQ(tonemap_to_srgb8(kInf, 3e38f, -0.0f, 1.0f), (std::array<uint8_t, 3>{255, 255, 0}));
  EXPECT_EQ(tonemap_to_srgb8(1.0f, 1.0f, 1.0f, kNaN), (std::array<uint8_t, 3>{0, 0, 0}));
  EXPECT_EQ(tonemap_to_srgb8(1.0f, 1.0f, 1.0f, -1.0f), (std::array<uint8_t, 3>{0, 0, 0}));
  EXPECT_EQ(tonemap_to_srgb8(kInf, 1.0f, 1.0f, 0.0f), (std::array<uint8_t, 3>{0, 0, 0}));
  EXPECT_EQ(tonemap_to_srgb8(3e38f, 1.0f, 0.0f, 3e38f), (std::array<uint8_t, 3>{255, 255, 0}));
  for (float v : {kNaN, kInf, -kInf, -1.0f, 3e38f, std::numeric_limits<float>::denorm_min()}) {
    const float t = tonemap_channel(v, 1.0f);
    EXPECT_FALSE(std::isnan(t)) << v;
    EXPECT_GE(t, 0.0f) << v;
    EXPECT_LE(t, 1.0f) << v;
  }
}

// --- PNG ---

TEST_F(ImageIo, PngRoundTripMatchesTonemap) {
  const std::vector<float> values = {0.0f,   0.0087554f, 0.1f,  0.18f, 1.0f, 2.0f, 7.0f,
                                     100.0f, kNaN,       -1.0f, kInf,  0.5f, 0.01f};
  const ImageRGBA32F image = image_from_values(5, 3, values);
  const float exposure = 1.5f;
  const fs::path path = dir_ / "tonemapped.png";
  write_png(path, image, exposure);
  const ImageRGBA8 back = read_png(path);
  ASSERT_EQ(back.width, 5u);
  ASSERT_EQ(back.height, 3u);
  ASSERT_EQ(back.rgba.size(), 5u * 3u * 4u);
  for (size_t pixel = 0; pixel < 15; ++pixel) {
    const float* p = &image.rgba[pixel * 4];
    const std::array<uint8_t, 3> expected = tonemap_to_srgb8(p[0], p[1], p[2], exposure);
    EXPECT_EQ(back.rgba[pixel * 4 + 0], expected[0]) << pixel;
    EXPECT_EQ(back.rgba[pixel * 4 + 1], expected[1]) << pixel;
    EXPECT_EQ(back.rgba[pixel * 4 + 2], expected[2]) << pixel;
    EXPECT_EQ(back.rgba[pixel * 4 + 3], 255) << pixel;  // alpha is not the image's alpha
  }
  EXPECT_EQ(back.rgba[0], 0);  // first value 0 -> black
}

TEST_F(ImageIo, PngRgba8RoundTripIsExact) {
  // Every byte value, in every channel (alpha included), non-square, rows distinguishable.
  const uint32_t width = 64, height = 16;
  std::vector<uint8_t> bytes(width * height * 4);
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = uint8_t((i * 7 + i / 256) & 0xFF);
  const fs::path path = dir_ / "raw.png";
  write_png_rgba8(path, width, height, bytes);
  const ImageRGBA8 back = read_png(path);
  EXPECT_EQ(back.width, width);
  EXPECT_EQ(back.height, height);
  EXPECT_EQ(back.rgba, bytes);
}

}  // namespace
}  // namespace shafts
