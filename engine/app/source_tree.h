// Finding the repository's own files (scenes/, glsl/, bench/plot.py) at run
// time without compiling in any machine's path: the working directory first
// (the repository root, as the README's commands run), else the first folder
// above the executable that has the file (build/shafts -> the source tree it
// was built in).
#pragma once
#include <filesystem>
#include <optional>

namespace shafts {

// `relative` (a regular file, relative to the root) under the working
// directory, else under the nearest folder above the running executable;
// nullopt when neither has it.
std::optional<std::filesystem::path> find_in_source_tree(const std::filesystem::path& relative);

}  // namespace shafts
