#include "engine/vk/gpu_timer.h"

#include <stdexcept>

#include "engine/vk/vk_check.h"

namespace shafts {
namespace {

// Results come in the order of the bits: input-assembly primitives,
// clipping primitives, fragment-shader invocations.
constexpr VkQueryPipelineStatisticFlags kStatistics =
    VK_QUERY_PIPELINE_STATISTIC_INPUT_ASSEMBLY_PRIMITIVES_BIT |
    VK_QUERY_PIPELINE_STATISTIC_CLIPPING_PRIMITIVES_BIT |
    VK_QUERY_PIPELINE_STATISTIC_FRAGMENT_SHADER_INVOCATIONS_BIT;

}  // namespace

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
  if (d.pipeline_statistics) {
    VkQueryPoolCreateInfo s = {VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    s.queryType = VK_QUERY_TYPE_PIPELINE_STATISTICS;
    s.queryCount = max_passes;
    s.pipelineStatistics = kStatistics;
    VK_CHECK(vkCreateQueryPool(d.device, &s, nullptr, &t.statistics_pool));
    set_debug_name(d, t.statistics_pool, (std::string(name) + " statistics").c_str());
    vkResetQueryPool(d.device, t.statistics_pool, 0, max_passes);
  }
  // Only a precise occlusion query counts samples; an imprecise one may
  // report any non-zero number for "some passed", which is no count.
  if (d.occlusion_precise) {
    VkQueryPoolCreateInfo o = {VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    o.queryType = VK_QUERY_TYPE_OCCLUSION;
    o.queryCount = max_passes;
    VK_CHECK(vkCreateQueryPool(d.device, &o, nullptr, &t.occlusion_pool));
    set_debug_name(d, t.occlusion_pool, (std::string(name) + " occlusion").c_str());
    vkResetQueryPool(d.device, t.occlusion_pool, 0, max_passes);
  }
  return t;
}

void destroy_gpu_timer(Device& d, GpuTimer& t) {
  vkDestroyQueryPool(d.device, t.pool, nullptr);
  vkDestroyQueryPool(d.device, t.statistics_pool, nullptr);
  vkDestroyQueryPool(d.device, t.occlusion_pool, nullptr);
  t = GpuTimer{};
}

void GpuTimer::reset(VkCommandBuffer cmd) {
  names.clear();
  open.clear();
  counted.clear();
  counting = false;
  if (pool) vkCmdResetQueryPool(cmd, pool, 0, 2 * capacity);
  if (statistics_pool) vkCmdResetQueryPool(cmd, statistics_pool, 0, capacity);
  if (occlusion_pool) vkCmdResetQueryPool(cmd, occlusion_pool, 0, capacity);
}

void GpuTimer::reset_host(const Device& d) {
  names.clear();
  open.clear();
  counted.clear();
  counting = false;
  if (pool) vkResetQueryPool(d.device, pool, 0, 2 * capacity);
  if (statistics_pool) vkResetQueryPool(d.device, statistics_pool, 0, capacity);
  if (occlusion_pool) vkResetQueryPool(d.device, occlusion_pool, 0, capacity);
}

void GpuTimer::begin(VkCommandBuffer cmd, const std::string& name) {
  if (!pool) return;
  if (names.size() >= capacity)
    throw std::runtime_error("GpuTimer: more than " + std::to_string(capacity) + " passes (at \"" +
                             name + "\")");
  uint32_t index = uint32_t(names.size());
  names.push_back(name);
  counted.push_back(false);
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

void GpuTimer::begin_counters(VkCommandBuffer cmd) {
  if (!pool || !can_count()) return;
  if (open.empty()) throw std::runtime_error("GpuTimer: counters without an open pass");
  uint32_t index = open.back();
  if (counted[index] || counting)
    throw std::runtime_error("GpuTimer: \"" + names[index] + "\" is counted twice");
  counted[index] = true;
  counting = true;
  if (statistics_pool) vkCmdBeginQuery(cmd, statistics_pool, index, 0);
  if (occlusion_pool) vkCmdBeginQuery(cmd, occlusion_pool, index, VK_QUERY_CONTROL_PRECISE_BIT);
}

void GpuTimer::end_counters(VkCommandBuffer cmd) {
  if (!pool || !can_count()) return;
  if (!counting) throw std::runtime_error("GpuTimer: end_counters without begin_counters");
  uint32_t index = open.back();
  counting = false;
  if (occlusion_pool) vkCmdEndQuery(cmd, occlusion_pool, index);
  if (statistics_pool) vkCmdEndQuery(cmd, statistics_pool, index);
}

std::vector<PassCounters> GpuTimer::read_counters(const Device& d) const {
  std::vector<PassCounters> out(names.size());
  if (!pool) return out;
  if (counting) throw std::runtime_error("GpuTimer: counters begun but not ended");
  // One query at a time: the passes without counters have reset queries that
  // were never begun, which a ranged read with WAIT_BIT would wait on forever.
  for (uint32_t i = 0; i < names.size(); ++i) {
    if (!counted[i]) continue;
    if (statistics_pool) {
      uint64_t v[3] = {};
      VK_CHECK(vkGetQueryPoolResults(d.device, statistics_pool, i, 1, sizeof v, v, sizeof v,
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
      out[i].triangles = int64_t(v[0]);
      out[i].triangles_clipped = int64_t(v[1]);
      out[i].fragments_shaded = int64_t(v[2]);
    }
    if (occlusion_pool) {
      uint64_t v = 0;
      VK_CHECK(vkGetQueryPoolResults(d.device, occlusion_pool, i, 1, sizeof v, &v, sizeof v,
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
      out[i].fragments_written = int64_t(v);
    }
  }
  return out;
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
