// The sample scenes as tests load them (scenes/*.gltf of the source tree),
// and a frame of one at a small size.
#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "engine/scene/frame_spec.h"
#include "engine/scene/scene.h"

namespace shafts::test {

inline std::shared_ptr<const Scene> sample_scene(const char* name) {
  return std::make_shared<const Scene>(
      load_scene(std::string(SHAFTS_SOURCE_DIR) + "/scenes/" + name + ".gltf"));
}

// The scene's own frame, at w x h.
inline FrameSpec small(std::shared_ptr<const Scene> scene, uint32_t w, uint32_t h) {
  FrameSpec s = spec_from_scene(std::move(scene));
  s.width = w;
  s.height = h;
  return s;
}

}  // namespace shafts::test
