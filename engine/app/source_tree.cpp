#include "engine/app/source_tree.h"

namespace shafts {

std::optional<std::filesystem::path> find_in_source_tree(const std::filesystem::path& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_regular_file(relative, ec)) return relative;
  // Linux: the executable's own path, whatever the working directory is.
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return std::nullopt;
  for (fs::path dir = exe.parent_path(); !dir.empty(); dir = dir.parent_path()) {
    if (fs::is_regular_file(dir / relative, ec)) return dir / relative;
    if (dir == dir.root_path()) break;
  }
  return std::nullopt;
}

}  // namespace shafts
