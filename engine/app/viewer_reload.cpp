#include "engine/app/viewer_reload.h"

#include <unistd.h>

#include <cstdlib>
#include <iostream>
#include <optional>
#include <random>

#include "engine/app/source_tree.h"

namespace shafts {
namespace fs = std::filesystem;
namespace {

// A folder of its own under the temporary directory, removed at exit.
fs::path make_temp_dir() {
  std::random_device rd;
  fs::path p = fs::temp_directory_path() /
               ("shafts-shaders-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
  fs::create_directories(p);
  return p;
}

// glsl/ in the working directory, else in the installed data or the source
// tree (engine/app/source_tree.h).
std::optional<fs::path> find_glsl_dir() {
  if (auto header = find_data_file("glsl/shared_types.h")) return header->parent_path();
  return std::nullopt;
}

}  // namespace

HotReload::~HotReload() {
  if (!shader_dir.empty()) {
    std::error_code ec;
    fs::remove_all(shader_dir, ec);
  }
}

void start_hot_reload(HotReload& h, const std::string& glsl_dir, bool scripted) {
  if (glsl_dir == "off" || (scripted && glsl_dir.empty())) {
    h.status = "hot reload off";
    return;
  }
  // The sources, the compiler, and a folder for the SPIR-V that
  // SHAFTS_SHADER_DIR points to (with the user's own .spv copied in first).
  std::optional<fs::path> src =
      glsl_dir.empty() ? find_glsl_dir() : std::optional(fs::path(glsl_dir));
  std::optional<fs::path> compiler = ShaderReloader::find_in_path("glslangValidator");
  if (!src) {
    h.status = "hot reload off: no glsl/ found (--glsl DIR)";
  } else if (!compiler) {
    h.status = "hot reload off: glslangValidator is not in PATH";
  } else {
    h.shader_dir = make_temp_dir();
    if (const char* user = std::getenv("SHAFTS_SHADER_DIR"); user && *user) {
      std::error_code ec;
      for (const fs::directory_entry& e : fs::directory_iterator(user, ec))
        if (e.path().extension() == ".spv")
          fs::copy_file(e.path(), h.shader_dir / e.path().filename(), ec);
    }
    setenv("SHAFTS_SHADER_DIR", h.shader_dir.c_str(), 1);
    h.reloader = std::make_unique<ShaderReloader>(*src, h.shader_dir, *compiler);
    h.status = "watching " + src->string();
  }
}

bool poll_hot_reload(HotReload& h, Renderer& renderer,
                     const std::function<FrameSpec()>& probe_frame) {
  if (!h.reloader) return false;
  auto now = std::chrono::steady_clock::now();
  if (now - h.last_poll < std::chrono::duration<double>(kReloadPollSeconds)) return false;
  h.last_poll = now;
  ShaderReloadResult r = h.reloader->poll();
  if (!r.changed) return false;
  if (!r.ok) {
    h.error = r.log;  // the old pipelines stay
    std::cerr << "view: hot reload failed, keeping the old shaders:\n" << r.log;
    return false;
  }
  std::string names;
  for (const std::string& n : r.compiled) names += (names.empty() ? "" : " ") + n;
  if (r.compiled.empty()) return false;
  renderer.reload_shaders();
  // A frame without the window, so that a shader that compiled but cannot
  // make a pipeline is caught here, not in a frame holding a swapchain image.
  try {
    FrameHook hook;
    hook.readback = false;
    renderer.render(probe_frame(), {}, &hook);
    h.error.clear();
    h.status = "reloaded " + names;
    std::cout << "view: reloaded " << names << std::endl;
    return true;
  } catch (const std::exception& e) {
    h.reloader->revert_last();
    renderer.reload_shaders();
    h.error = std::string("new SPIR-V rejected, old shaders restored: ") + e.what();
    std::cerr << "view: " << h.error << "\n";
    return false;
  }
}

bool rebuild_shaders(HotReload& h, Renderer& renderer) {
  if (!h.reloader) return false;
  ShaderReloadResult r = h.reloader->rebuild_all();
  if (!r.ok) {
    h.error = r.log;
    return false;
  }
  renderer.reload_shaders();
  h.error.clear();
  h.status = "rebuilt " + std::to_string(r.compiled.size()) + " shaders";
  return true;
}

}  // namespace shafts
