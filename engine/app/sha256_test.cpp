// sha256_file, the hash `shafts batch` records for each input file: the
// known-answer vectors of FIPS 180-2 (appendix B), each written to a file and
// hashed the way batch hashes a scene's inputs.
#include "engine/app/sha256.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <string>

namespace shafts {
namespace {

namespace fs = std::filesystem;

// A fresh temporary directory for the test's files, removed afterwards.
class Sha256File : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("shafts-sha256-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& bytes) {
    fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    EXPECT_EQ(fs::file_size(p), bytes.size());
    return p;
  }
  fs::path dir_;
};

TEST_F(Sha256File, EmptyMessage) {
  EXPECT_EQ(sha256_file(write("empty", "")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST_F(Sha256File, OneBlockMessageAbc) {
  EXPECT_EQ(sha256_file(write("abc", "abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST_F(Sha256File, TwoBlockMessage448Bits) {
  EXPECT_EQ(sha256_file(write("448", "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

// Longer than one read chunk (64 KiB), and not a multiple of it: the stream is
// hashed across chunks.
TEST_F(Sha256File, OneMillionTimesA) {
  EXPECT_EQ(sha256_file(write("million", std::string(1000000, 'a'))),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// Unreadable inputs have no hash (batch records null, and the render says why).
TEST_F(Sha256File, AMissingFileOrAFolderHasNone) {
  EXPECT_EQ(sha256_file(dir_ / "no-such-file"), std::nullopt);
  EXPECT_EQ(sha256_file(dir_), std::nullopt);
}

}  // namespace
}  // namespace shafts
