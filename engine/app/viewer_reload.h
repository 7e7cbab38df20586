// The viewer's shader hot reload (engine/vk/hot_reload.h): the sources it
// watches, the folder of SPIR-V that SHAFTS_SHADER_DIR points to while the
// viewer runs, and what the panel shows of it.
#pragma once
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "engine/frame/renderer.h"
#include "engine/vk/hot_reload.h"

namespace shafts {

struct HotReload {
  std::unique_ptr<ShaderReloader> reloader;  // none: hot reload is off
  std::filesystem::path shader_dir;          // its own, under the temporary directory
  std::string status, error;                 // for the panel
  std::chrono::steady_clock::time_point last_poll{};
  HotReload() = default;
  HotReload(const HotReload&) = delete;
  HotReload& operator=(const HotReload&) = delete;
  ~HotReload();  // removes shader_dir
};

// Starts watching `glsl_dir` (--glsl; "": glsl/ found as the data files are,
// unless `scripted`; "off": not at all). Sets SHAFTS_SHADER_DIR, so it comes
// before the renderer loads a shader.
void start_hot_reload(HotReload& h, const std::string& glsl_dir, bool scripted);

// Polls the sources (every quarter second at most) and installs what
// compiled, checked by rendering `probe_frame()` without the window; true
// when the shaders changed.
bool poll_hot_reload(HotReload& h, Renderer& renderer,
                     const std::function<FrameSpec()>& probe_frame);

// Recompiles every shader (F5); true when they were installed.
bool rebuild_shaders(HotReload& h, Renderer& renderer);

// The longest wait for input between frames while the view is still: the
// hot reload's poll interval.
inline constexpr double kReloadPollSeconds = 0.25;

}  // namespace shafts
