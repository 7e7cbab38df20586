// find_data_file: the working directory first, then the installed data beside
// the executable, then the source tree of the build the executable is in.
// Where the build directory sits does not matter: the source tree these
// tests compare with is CMake's (SHAFTS_SOURCE_DIR), and the layouts of an
// installation and of builds are made in temporary folders.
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
  // A file with `text` at dir_/relative (folders made).
  fs::path put(const fs::path& relative, const std::string& text = "x\n") {
    fs::create_directories((dir_ / relative).parent_path());
    std::ofstream(dir_ / relative) << text;
    return dir_ / relative;
  }
  fs::path old_, dir_;
};

bool same_file(const std::optional<fs::path>& found, const fs::path& want) {
  std::error_code ec;
  return found && fs::equivalent(*found, want, ec);
}

TEST_F(SourceTree, FindsAboveTheExecutableWhenTheWorkingDirectoryHasNothing) {
  // This test binary is in the build directory, wherever that is: the build's
  // shafts-source-tree file leads to CMake's source tree.
  auto found = find_data_file("glsl/shared_types.h");
  ASSERT_TRUE(found.has_value());
  EXPECT_TRUE(found->is_absolute()) << *found;
  EXPECT_TRUE(fs::is_regular_file(*found));
  EXPECT_EQ(found->filename(), "shared_types.h");
  EXPECT_TRUE(same_file(found, fs::path(SHAFTS_SOURCE_DIR) / "glsl" / "shared_types.h")) << *found;
}

TEST_F(SourceTree, TheWorkingDirectoryComesFirst) {
  fs::create_directories("glsl");
  std::ofstream("glsl/shared_types.h") << "// a stand-in\n";
  auto found = find_data_file("glsl/shared_types.h");
  ASSERT_TRUE(found.has_value());
  EXPECT_EQ(*found, fs::path("glsl/shared_types.h"));
}

TEST_F(SourceTree, AFileNowhereIsNotFound) {
  EXPECT_FALSE(find_data_file("no-such-folder/no-such-file.txt").has_value());
  // A folder is not a file.
  fs::create_directories("scenes/valley.gltf");
  auto found = find_data_file("scenes/valley.gltf");
  ASSERT_TRUE(found.has_value());  // the real one, in the build's source tree
  EXPECT_TRUE(fs::is_regular_file(*found)) << *found;
  EXPECT_TRUE(same_file(found, fs::path(SHAFTS_SOURCE_DIR) / "scenes" / "valley.gltf")) << *found;
}

// An installation: PREFIX/bin/shafts finds PREFIX/share/shafts/..., before a
// source tree above it.
TEST_F(SourceTree, AnInstalledExecutableFindsItsPrefixsDataFirst) {
  EXPECT_EQ(data_dir_from_bin(), fs::path("../share/shafts"));  // the GNU layout
  put("tree/scenes/valley.gltf", "tree\n");
  const fs::path exe = put("tree/prefix/bin/shafts");
  const fs::path data = put("tree/prefix/share/shafts/scenes/valley.gltf", "installed\n");
  auto found = find_data_file("scenes/valley.gltf", exe);
  EXPECT_TRUE(same_file(found, data)) << found.value_or("(none)");
  EXPECT_EQ(*found, found->lexically_normal());
  // Without it, the folder above.
  fs::remove(data);
  EXPECT_TRUE(
      same_file(find_data_file("scenes/valley.gltf", exe), dir_ / "tree/scenes/valley.gltf"));
  EXPECT_FALSE(find_data_file("scenes/noon.gltf", exe).has_value());
}

// A build directory anywhere: its shafts-source-tree file names the source
// tree relative to the build directory.
TEST_F(SourceTree, ABuildOutsideTheSourceTreeFindsItThroughItsLinkFile) {
  const fs::path source = put("src/scenes/valley.gltf", "source\n");
  const fs::path exe = put("elsewhere/build/shafts");
  EXPECT_FALSE(find_data_file("scenes/valley.gltf", exe).has_value());
  put(fs::path("elsewhere/build") / kSourceTreeLinkFile, "../../src\n");
  auto found = find_data_file("scenes/valley.gltf", exe);
  EXPECT_TRUE(same_file(found, source)) << found.value_or("(none)");
  EXPECT_EQ(*found, found->lexically_normal());
  // The working directory still comes first.
  put("scenes/valley.gltf", "cwd\n");
  EXPECT_EQ(find_data_file("scenes/valley.gltf", exe), fs::path("scenes/valley.gltf"));
  // A link file naming a folder without the file finds nothing there.
  fs::remove(dir_ / "scenes/valley.gltf");
  put(fs::path("elsewhere/build") / kSourceTreeLinkFile, "../nothing\n");
  EXPECT_FALSE(find_data_file("scenes/valley.gltf", exe).has_value());
}

}  // namespace
}  // namespace shafts
