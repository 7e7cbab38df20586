#include "engine/app/source_tree.h"

#include <fstream>
#include <string>

#ifndef SHAFTS_DATA_FROM_BIN  // set by CMake from GNUInstallDirs
#define SHAFTS_DATA_FROM_BIN "../share/shafts"
#endif

namespace shafts {

namespace fs = std::filesystem;

fs::path data_dir_from_bin() { return SHAFTS_DATA_FROM_BIN; }

namespace {

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// The source tree named by a build's `shafts-source-tree` file in `dir`.
std::optional<fs::path> source_tree_of_build(const fs::path& dir) {
  std::ifstream in(dir / kSourceTreeLinkFile);
  std::string line;
  if (!in || !std::getline(in, line) || line.empty()) return std::nullopt;
  return dir / line;
}

}  // namespace

std::optional<fs::path> find_data_file(const fs::path& relative, const fs::path& executable) {
  if (is_file(relative)) return relative;
  const fs::path bin = executable.parent_path();
  if (bin.empty()) return std::nullopt;
  if (fs::path p = (bin / data_dir_from_bin() / relative).lexically_normal(); is_file(p)) return p;
  if (auto tree = source_tree_of_build(bin))
    if (fs::path p = (*tree / relative).lexically_normal(); is_file(p)) return p;
  for (fs::path dir = bin; !dir.empty(); dir = dir.parent_path()) {
    if (is_file(dir / relative)) return dir / relative;
    if (dir == dir.root_path()) break;
  }
  return std::nullopt;
}

std::optional<fs::path> find_data_file(const fs::path& relative) {
  std::error_code ec;
  // Linux: the executable's own path, whatever the working directory is.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return is_file(relative) ? std::optional<fs::path>(relative) : std::nullopt;
  return find_data_file(relative, exe);
}

}  // namespace shafts
