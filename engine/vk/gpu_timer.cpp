#include "engine/vk/gpu_timer.h"

#include <stdexcept>

#include "engine/vk/vk_check.h"

namespace shafts {

GpuTimer create_gpu_timer(Device& d, const char* name, uint32_t max_passes) {
  GpuTimer t;
  t.capacity = max_passes;
  // timestampValidBits 0: the queue family writes no timestamps; the timer
  // then records nothing and reports nothing rather than garbage.
  if (d.timestamp_valid_bits == 0 || max_passes == 0) return t;
  t.period_ns = d.properties.limits.timestampPeriod;
  t.valid_mask =
      d.timestamp_valid_bits >= 64 ? ~uint64_t(0) : (uint64_t(1) << d.timestamp_valid_bits) - 1;
  VkQueryPoolCreateInfo info = {VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  info.queryType = VK_QUERY_TYPE_TIMESTAMP;
  info.queryCount = 2 * max_passes;
  VK_CHECK(vkCreateQueryPool(d.device, &info, nullptr, &t.pool));
  set_debug_name(d, t.pool, name);
  // Queries must be reset before their first use; do it now so a timer that
  // is read before any reset(cmd) is still valid.
  vkResetQueryPool(d.device, t.pool, 0, info.queryCount);
  return t;
}

void destroy_gpu_timer(Device& d, GpuTimer& t) {
  vkDestroyQueryPool(d.device, t.pool, nullptr);
  t = GpuTimer{};
}

void GpuTimer::reset(VkCommandBuffer cmd) {
  names.clear();
  open.clear();
  if (pool) vkCmdResetQueryPool(cmd, pool, 0, 2 * capacity);
}

void GpuTimer::reset_host(const Device& d) {
  names.clear();
  open.clear();
  if (pool) vkResetQueryPool(d.device, pool, 0, 2 * capacity);
}

void GpuTimer::begin(VkCommandBuffer cmd, const std::string& name) {
  if (!pool) return;
  if (names.size() >= capacity)
    throw std::runtime_error("GpuTimer: more than " + std::to_string(capacity) + " passes (at \"" +
                             name + "\")");
  uint32_t index = uint32_t(names.size());
  names.push_back(name);
  open.push_back(index);
  vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool, 2 * index);
}

void GpuTimer::end(VkCommandBuffer cmd) {
  if (!pool) return;
  if (open.empty()) throw std::runtime_error("GpuTimer: end without begin");
  uint32_t index = open.back();
  open.pop_back();
  vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool, 2 * index + 1);
}

std::vector<std::pair<std::string, double>> GpuTimer::read_ms(const Device& d) const {
  std::vector<std::pair<std::string, double>> out;
  if (!pool || names.empty()) return out;
  if (!open.empty())
    throw std::runtime_error("GpuTimer: \"" + names[open.back()] + "\" was begun but not ended");
  std::vector<uint64_t> ticks(2 * names.size());
  VK_CHECK(vkGetQueryPoolResults(d.device, pool, 0, uint32_t(ticks.size()),
                                 ticks.size() * sizeof(uint64_t), ticks.data(), sizeof(uint64_t),
                                 VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  for (size_t i = 0; i < names.size(); ++i) {
    // Only the low timestampValidBits are meaningful; the masked difference
    // is right across a wrap of the counter.
    uint64_t delta = ((ticks[2 * i + 1] & valid_mask) - (ticks[2 * i] & valid_mask)) & valid_mask;
    out.emplace_back(names[i], double(delta) * period_ns * 1e-6);
  }
  return out;
}

}  // namespace shafts
