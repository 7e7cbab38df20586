// Per-pass GPU time from timestamp queries: two per pass, written at
// ALL_COMMANDS so a pass's interval runs from the end of the work before it
// to the end of its own work (passes on one queue run in order, so the
// intervals tile the frame).
//
//   GpuTimer timer = create_gpu_timer(device, "frame", 64);
//   timer.reset(cmd);  timer.begin(cmd, "sky"); ...; timer.end(cmd);  ... submit, wait
//   for (auto& [name, ms] : timer.read_ms(device)) ...
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "engine/vk/device.h"

namespace shafts {

struct GpuTimer {
  VkQueryPool pool = VK_NULL_HANDLE;  // null when the queue has no timestamps
  uint32_t capacity = 0;              // passes
  double period_ns = 0;               // timestampPeriod
  uint64_t valid_mask = 0;            // timestampValidBits of the queue family
  std::vector<std::string> names;     // one per begin, in begin order
  std::vector<uint32_t> open;         // begun, not yet ended (begin/end may nest)

  bool supported() const { return pool != VK_NULL_HANDLE; }
  // Resets the queries in the command buffer (outside a render pass) and
  // forgets the names: call first in each frame's commands.
  void reset(VkCommandBuffer cmd);
  // The same from the host (hostQueryReset), when no command buffer is open.
  void reset_host(const Device& device);
  // Throws past `capacity` passes. No-ops without timestamp support.
  void begin(VkCommandBuffer cmd, const std::string& name);
  void end(VkCommandBuffer cmd);
  // After the submit has completed (waits for the results if not). Milliseconds
  // per pass in begin order; empty without timestamp support. Throws when a
  // begin has no end.
  std::vector<std::pair<std::string, double>> read_ms(const Device& device) const;
};

GpuTimer create_gpu_timer(Device& device, const char* name, uint32_t max_passes);
void destroy_gpu_timer(Device& device, GpuTimer& timer);

}  // namespace shafts
