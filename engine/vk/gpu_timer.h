// Per-pass GPU time from timestamp queries: two per pass, written at
// ALL_COMMANDS so a pass's interval runs from the end of the work before it
// to the end of its own work (passes on one queue run in order, so the
// intervals tile the frame).
//
//   GpuTimer timer = create_gpu_timer(device, "frame", 64);
//   timer.reset(cmd);  timer.begin(cmd, "sky"); ...; timer.end(cmd);  ... submit, wait
//   for (auto& [name, ms] : timer.read_ms(device)) ...
//
// Counters, optionally, for the passes that ask for them (a graphics pass,
// inside its render pass: begin_counters after vkCmdBeginRenderPass,
// end_counters before vkCmdEndRenderPass, one subpass): a pipeline-statistics
// query (triangles and fragment-shader invocations) and an occlusion query
// (samples that pass the depth test and are not discarded: the fragments
// that write). Each needs its device feature (Device::pipeline_statistics,
// Device::occlusion_precise); the counts the device cannot give read -1.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/vk/device.h"

namespace shafts {

// One pass's counts; every field is -1 where the pass was not counted or the
// device lacks the query.
struct PassCounters {
  int64_t triangles = -1;  // primitives the input assembler made (before clipping and culling)
  int64_t triangles_clipped =
      -1;                         // primitives the clipping stage put out (then culled, rasterized)
  int64_t fragments_shaded = -1;  // fragment-shader invocations (lavapipe: one per covered pixel)
  int64_t fragments_written =
      -1;  // samples past the depth test and not discarded (precise occlusion)
  bool counted() const { return triangles >= 0 || fragments_written >= 0; }
};

struct GpuTimer {
  VkQueryPool pool = VK_NULL_HANDLE;  // null when the queue has no timestamps
  uint32_t capacity = 0;              // passes
  double period_ns = 0;               // timestampPeriod
  uint64_t valid_mask = 0;            // timestampValidBits of the queue family
  std::vector<std::string> names;     // one per begin, in begin order
  std::vector<uint32_t> open;         // begun, not yet ended (begin/end may nest)
  // Counters (see above): null where the device lacks the query.
  VkQueryPool statistics_pool = VK_NULL_HANDLE;  // pipeline statistics, one query per pass
  VkQueryPool occlusion_pool = VK_NULL_HANDLE;   // precise occlusion, one query per pass
  std::vector<bool> counted;                     // per begin: begin_counters was called
  bool counting = false;                         // between begin_counters and end_counters

  bool supported() const { return pool != VK_NULL_HANDLE; }
  // Resets the queries in the command buffer (outside a render pass) and
  // forgets the names: call first in each frame's commands.
  void reset(VkCommandBuffer cmd);
  // The same from the host (hostQueryReset), when no command buffer is open.
  void reset_host(const Device& device);
  // Throws past `capacity` passes. No-ops without timestamp support.
  void begin(VkCommandBuffer cmd, const std::string& name);
  void end(VkCommandBuffer cmd);
  // Counters for the innermost open pass, inside its render pass (see above).
  // No-ops where the device has neither query; throws without an open pass,
  // when that pass is already counted, or on an end without a begin.
  bool can_count() const { return statistics_pool || occlusion_pool; }
  void begin_counters(VkCommandBuffer cmd);
  void end_counters(VkCommandBuffer cmd);
  // After the submit has completed (waits for the results if not). Milliseconds
  // per pass in begin order; empty without timestamp support. Throws when a
  // begin has no end.
  std::vector<std::pair<std::string, double>> read_ms(const Device& device) const;
  // The same for the counters: one per pass in begin order (uncounted: all -1).
  std::vector<PassCounters> read_counters(const Device& device) const;
};

GpuTimer create_gpu_timer(Device& device, const char* name, uint32_t max_passes);
void destroy_gpu_timer(Device& device, GpuTimer& timer);

}  // namespace shafts
