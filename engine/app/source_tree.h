// Finding shafts' own data files (scenes/, glsl/, bench/plot.py) at run time
// without compiling in any machine's path. Looked for, in order:
//  1. in the working directory (the repository root, as the README's commands
//     run);
//  2. in the installed data beside the executable: <exe dir>/../share/shafts
//     under the GNU layout (the relative path from the install's bin/ to its
//     data folder, data_dir_from_bin(), is what CMake compiles in);
//  3. in the source tree a build was configured from: CMake writes the file
//     `shafts-source-tree` next to the executables of a build, holding the
//     source tree's path relative to that folder, so a build directory
//     outside the source tree finds it too (an installed copy has no such
//     file);
//  4. in the first folder above the executable that has the file (an in-tree
//     build/shafts whose `shafts-source-tree` is gone).
#pragma once
#include <filesystem>
#include <optional>

namespace shafts {

// The name of the file, next to a build's executables, that names the source
// tree (relative to its own folder).
inline constexpr const char* kSourceTreeLinkFile = "shafts-source-tree";

// The installed data folder relative to the executable's folder
// ("../share/shafts" under the GNU layout).
std::filesystem::path data_dir_from_bin();

// `relative` (a regular file, relative to the data root) as found for the
// executable `executable`, in the order above; nullopt when none has it.
std::optional<std::filesystem::path> find_data_file(const std::filesystem::path& relative,
                                                    const std::filesystem::path& executable);

// The same for the running executable (/proc/self/exe).
std::optional<std::filesystem::path> find_data_file(const std::filesystem::path& relative);

}  // namespace shafts
