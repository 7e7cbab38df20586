// Shader hot reload for the viewer (engine/app/viewer.cpp): watches the GLSL
// sources (glsl/), recompiles what an edit affects with glslangValidator
// (found in PATH at run time) into a folder that SHAFTS_SHADER_DIR points to,
// where load_shader_code (engine/vk/pipelines.h) picks the new SPIR-V up when a
// pipeline is next created. The caller then drops the cached pipelines
// (Renderer::reload_shaders) so the next frame recreates them.
//
// What it compiles are the embedded shaders (engine/vk/pipelines.h,
// embedded_shaders): each under its own name from its stage file with its
// defines, as the build did (cmake/shaders.cmake). An edit of a stage file
// (.vert/.frag/.comp) recompiles every shader made from it; an edit of an
// include (.glsl/.h) every shader whose stage file includes it, directly or
// through other includes. The shaders of one poll are all compiled first and
// installed only if every one compiled: on an error nothing changes (the old
// SPIR-V, or the embedded code, stays in use) and the compiler's message is
// returned for the viewer to show. Changes are found by polling mtimes.
#pragma once
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace shafts {

struct ShaderReloadResult {
  bool changed = false;               // some source changed since the last poll
  bool ok = true;                     // every affected file compiled (and was installed)
  std::vector<std::string> compiled;  // shaders compiled, e.g. "terrain_clouds.frag"
  std::string log;                    // the compiler's messages on failure
};

class ShaderReloader {
 public:
  // `source_dir`: the GLSL sources; `out_dir`: where NAME.spv are installed
  // (created if missing). The first scan happens here: what exists now is
  // taken as what the program was built with, and only later edits count.
  ShaderReloader(std::filesystem::path source_dir, std::filesystem::path out_dir,
                 std::filesystem::path compiler);

  // Scans the sources; compiles and installs what changed (see above).
  ShaderReloadResult poll();
  // Recompiles and installs every shader (e.g. a "reload all" button).
  ShaderReloadResult rebuild_all();
  // Undoes the last successful install: each SPIR-V file it replaced gets its
  // old contents back (or is removed when there was none), for when the new
  // code compiled but could not be used.
  void revert_last();

  const std::filesystem::path& source_dir() const { return source_dir_; }
  const std::filesystem::path& out_dir() const { return out_dir_; }

  // The executable `name` in PATH, if any.
  static std::optional<std::filesystem::path> find_in_path(const std::string& name);

 private:
  // An embedded shader: its name, stage file and -D options.
  struct Shader {
    std::string name, source;
    std::vector<std::string> defines;
  };
  ShaderReloadResult compile(const std::vector<const Shader*>& shaders);
  std::map<std::string, std::filesystem::file_time_type> scan() const;

  std::filesystem::path source_dir_, out_dir_, compiler_;
  std::vector<Shader> shaders_;  // in embedded_shaders' order
  std::map<std::string, std::filesystem::file_time_type> mtimes_;
  // The last install: file name -> previous contents (nullopt: there was no file).
  std::map<std::string, std::optional<std::string>> previous_;
};

// Is `name` a shader stage file (.vert, .frag, .comp) rather than an include?
bool is_shader_stage(const std::string& name);

}  // namespace shafts
