// Shared by the GPU tests: every test runs with the validation layer and
// synchronization validation on (ctest sets SHAFTS_VALIDATE=1; the fixture
// also forces it), and a test fails if any validation message appeared while
// it ran, unless it says it expects them (the tests that show the checks can
// fail).
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "engine/vk/device.h"

namespace shafts::test {

class GpuTest : public ::testing::Test {
 protected:
  void SetUp() override { messages_before_ = validation_message_count(); }
  void TearDown() override {
    if (!expect_validation_messages_) {
      EXPECT_EQ(validation_message_count(), messages_before_)
          << "validation reported messages during this test (see stderr)";
    }
  }
  static DeviceOptions validated() {
    DeviceOptions o;
    o.validate = true;
    return o;
  }
  int messages_before_ = 0;
  bool expect_validation_messages_ = false;
};

// A fresh directory under the system temporary directory, removed at scope exit.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::random_device rd;
    path = std::filesystem::temp_directory_path() /
           ("shafts-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::filesystem::path operator/(const std::string& name) const { return path / name; }
};

}  // namespace shafts::test
