// Shared by the GPU tests: every test runs with the validation layer and
// synchronization validation on (ctest sets SHAFTS_VALIDATE=1; the fixture
// also forces it), and a test fails if any validation message appeared while
// it ran, unless it says it expects them (the tests that show the checks can
// fail).
#pragma once
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <random>
#include <string>
#include <string_view>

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

// Whether a message since the first `before` (a validation_message_count()
// taken before the hazard) has an id that starts with `id` and whose text
// holds every one of `words`: a negative test's proof that the
// layer saw the hazard it made, not some other one. Layers differ in what
// they name (an image, its view, the command buffer), so tests pick words
// that each layer's message for that hazard has.
inline bool reported(int before, std::string_view id,
                     std::initializer_list<std::string_view> words) {
  for (const ValidationMessage& m : validation_messages_since(before)) {
    if (m.id.rfind(id, 0) != 0) continue;
    bool every = true;
    for (std::string_view w : words) every = every && m.text.find(w) != std::string::npos;
    if (every) return true;
  }
  return false;
}
// A debug name as one of reported()'s words: "" (in every text) where the
// device names nothing (debug_utils absent or masked: SHAFTS_DEVICE_WITHOUT),
// so the check rests on the id and the other words.
inline std::string_view debug_name(const Device& device, std::string_view name) {
  return device.debug_utils ? name : std::string_view();
}
// The ids of those messages, for a failure's text.
inline std::string reported_ids(int before) {
  std::string ids;
  for (const ValidationMessage& m : validation_messages_since(before))
    ids += (ids.empty() ? "" : ", ") + m.id;
  return ids.empty() ? "no message" : ids;
}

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
