// The renderer: owns the device and everything that lives across frames
// (persistent tables, the transient image pool, pipelines, the uniform buffer,
// the GPU timer). Each render() builds the frame's graph, compiles it against
// the device's format support, records, submits and reads back.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/image_io.h"
#include "engine/frame/frame.h"
#include "engine/vk/device.h"
#include "engine/vk/gpu_timer.h"
#include "engine/vk/record.h"
#include "engine/vk/resources.h"
#include "passes/terrain.h"

namespace shafts {

struct PassTime {
  std::string pass;
  double ms = 0;
  PassCounters counters;  // with RecordOptions::counters, for graphics passes
};

struct RenderResult {
  ImageRGBA32F hdr;  // linear radiance, as stored in the RGBA16F offscreen image
  ImageRGBA8 ldr;    // tonemapped sRGB by the output pass
  std::vector<PassTime> pass_ms;
  std::string graph_text;  // the compiled graph of this frame (dump_text)
  // The frame's transient images' memory (CompiledGraph): without aliasing
  // and with it, in bytes the device asked for, and whether this frame aliased.
  uint64_t transient_bytes = 0, aliased_transient_bytes = 0;
  bool aliasing = false;
  std::vector<IntermediateImage> intermediates;  // with RecordOptions::read_back_intermediates
  double wall_ms = 0;                            // record + submit + wait, host clock
  // Shafts (passes/shafts.h), when the frame has the pass: the fraction of
  // the view volume's depth along the slice normal that the slices span
  // (1 for fullvolume, 0 for raymarch), the mean fraction of the screen a
  // slice covers, the slices drawn, and the pixels clamped at zero (read back
  // with hdr; -1 without the pass or without a readback).
  bool shafts = false;
  double shaft_coverage = 0, shaft_fill = 0;
  uint32_t shaft_slices = 0;
  int64_t shaft_clamped_pixels = -1;
};

// The viewer's way into a frame (engine/app/viewer.cpp). After the frame's passes
// and final barriers (hdr and ldr are then in TRANSFER_SRC_OPTIMAL, visible to
// transfer reads), `record` adds commands to the same command buffer (e.g. a
// blit of ldr into a swapchain image and a UI pass; `timer`, when not null,
// times them like a pass). The submit waits for `wait` at `wait_stages` and
// signals `signal` (either may be null), then render() waits for it as usual;
// hdr and ldr are read back only when `readback` is set.
struct FrameHook {
  std::function<void(VkCommandBuffer cmd, const Image& hdr, const Image& ldr, GpuTimer* timer)>
      record;
  VkSemaphore wait = VK_NULL_HANDLE;
  VkPipelineStageFlags2 wait_stages = VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT;
  VkSemaphore signal = VK_NULL_HANDLE;
  bool readback = true;
};

class Renderer {
 public:
  explicit Renderer(const DeviceOptions& options);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  RenderResult render(const FrameSpec& spec, const RecordOptions& options = {},
                      const FrameHook* hook = nullptr);
  // The graph render() would run now for `spec`, compiled for this device.
  enum class GraphFormat { Text, Dot, Json };
  std::string graph_text(const FrameSpec& spec, GraphFormat format = GraphFormat::Text) const;
  Device& device() { return *device_; }
  // Forget the persistent tables (the next frame recomputes them).
  void invalidate_persistent();
  // Shader hot reload (engine/vk/hot_reload.h): waits for the device, drops every
  // cached pipeline and forgets the persistent tables, so the next frame
  // recreates them from load_shader_code (which reads $SHAFTS_SHADER_DIR).
  void reload_shaders();

 private:
  std::array<bool, kPersistentCount> valid_for(const FrameSpec& spec) const;
  // Drops the key of `p` and of every persistent image made from it.
  void invalidate(Persistent p);
  // Makes each persistent image the compiled frame imports that is missing,
  // or that lacks the extent, format or usage the plan needs (dropping its
  // contents). True when one of them was imported as valid: the frame must
  // then be built again, to redraw it.
  bool make_persistent_images(const FrameGraph& f, const CompiledGraph& c);
  void upload_terrain(const FrameSpec& spec);  // the mesh's buffers, once per scene
  void upload_clouds(const FrameSpec& spec);   // the density texture, once per scene

  std::unique_ptr<Device> device_;
  ImagePool pool_;
  PipelineCache pipelines_;
  Buffer uniforms_{};
  GpuTimer timer_{};
  std::array<Image, kPersistentCount> persistent_{};
  std::array<std::string, kPersistentCount> persistent_key_{};
  // The terrain's mesh (passes/terrain.h, terrain_import).
  Buffer terrain_vertices_{}, terrain_indices_{};
  // Whose terrain the buffers hold; kept alive (like cloud_scene_) so that a new
  // scene cannot reuse its address and be taken for it (a raw address can be
  // a freed scene's: tests/terrain_test.cpp,
  // ASceneAtAFreedScenesAddressGetsItsOwnTerrain).
  std::shared_ptr<const Scene> terrain_scene_;
  Image cloud_density_{};  // passes/clouds.h: upload_cloud_density
  // Whose clouds cloud_density_ holds; kept alive so that a new scene cannot
  // reuse its address and be taken for it.
  std::shared_ptr<const Scene> cloud_scene_;
};

}  // namespace shafts
