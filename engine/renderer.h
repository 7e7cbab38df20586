// The renderer: owns the device and everything that lives across frames
// (persistent tables, the transient image pool, pipelines, the uniform buffer,
// the GPU timer). Each render() builds the frame's graph, compiles it against
// the device's format support, records, submits and reads back.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "engine/device.h"
#include "engine/frame.h"
#include "engine/gpu_timer.h"
#include "engine/image_io.h"
#include "engine/record.h"
#include "engine/resources.h"
#include "passes/terrain.h"

namespace shafts {

struct PassTime {
  std::string pass;
  double ms = 0;
};

struct RenderResult {
  ImageRGBA32F hdr;  // linear radiance, as stored in the RGBA16F offscreen image
  ImageRGBA8 ldr;    // tonemapped sRGB by the output pass
  std::vector<PassTime> pass_ms;
  std::string graph_text;  // the compiled graph of this frame (dump_text)
  double wall_ms = 0;      // record + submit + wait, host clock
};

class Renderer {
 public:
  explicit Renderer(const DeviceOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  RenderResult render(const FrameSpec& spec, const RecordOptions& options = {});
  // The graph render() would run now for `spec`, compiled for this device.
  std::string graph_text(const FrameSpec& spec, bool dot = false) const;
  Device& device() { return *device_; }
  // Forget the persistent tables (the next frame recomputes them).
  void invalidate_persistent();

 private:
  std::array<bool, kPersistentCount> valid_for(const FrameSpec& spec) const;
  void ensure_persistent_images();
  const TerrainBuffers* upload_scene(const FrameSpec& spec);

  std::unique_ptr<Device> device_;
  ImagePool pool_;
  PipelineCache pipelines_;
  Buffer uniforms_{};
  GpuTimer timer_{};
  std::array<Image, kPersistentCount> persistent_{};
  std::array<std::string, kPersistentCount> persistent_key_{};
  TerrainBuffers terrain_{};
  const Scene* uploaded_scene_ = nullptr;  // whose terrain terrain_ holds
};

}  // namespace shafts
