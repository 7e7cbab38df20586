// find_in_source_tree: the working directory first, else above the executable
// (this test binary is in the build folder, inside or beside the source tree).
#include "engine/app/source_tree.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

namespace shafts {
namespace {

namespace fs = std::filesystem;

// Runs the test body from a fresh empty temporary directory, restoring the
// working directory afterwards.
class SourceTree : public ::testing::Test {
 protected:
  void SetUp() override {
    old_ = fs::current_path();
    dir_ = fs::temp_directory_path() /
           ("shafts-source-tree-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
    fs::current_path(dir_);
  }
  void TearDown() override {
    fs::current_path(old_);
    fs::remove_all(dir_);
  }
  fs::path old_, dir_;
};

TEST_F(SourceTree, FindsAboveTheExecutableWhenTheWorkingDirectoryHasNothing) {
  auto found = find_in_source_tree("glsl/shared_types.h");
  ASSERT_TRUE(found.has_value());
  EXPECT_TRUE(found->is_absolute()) << *found;
  EXPECT_TRUE(fs::is_regular_file(*found));
  EXPECT_EQ(found->filename(), "shared_types.h");
}

TEST_F(SourceTree, TheWorkingDirectoryComesFirst) {
  fs::create_directories("glsl");
  std::ofstream("glsl/shared_types.h") << "// a stand-in\n";
  auto found = find_in_source_tree("glsl/shared_types.h");
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(*found, fs::path("glsl/shared_types.h"));
}

TEST_F(SourceTree, AFileNowhereIsNotFound) {
  EXPECT_FALSE(find_in_source_tree("no-such-folder/no-such-file.txt").has_value());
  // A folder is not a file.
  fs::create_directories("scenes/valley.gltf");
  auto found = find_in_source_tree("scenes/valley.gltf");
  ASSERT_TRUE(found.has_value());  // the real one, above the executable
  EXPECT_TRUE(fs::is_regular_file(*found)) << *found;
}

}  // namespace
}  // namespace shafts
