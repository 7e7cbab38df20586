#include "engine/core/host.h"

#include <sched.h>

#include <fstream>
#include <sstream>
#include <thread>

namespace shafts {

namespace {

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t") - a + 1);
}

}  // namespace

HostInfo host_from_cpuinfo(const std::string& cpuinfo, unsigned logical_cpus) {
  HostInfo h;
  h.logical_cpus = logical_cpus;
  std::istringstream in(cpuinfo);
  bool model = false, flags = false;
  for (std::string line; std::getline(in, line) && !(model && flags);) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = trimmed(line.substr(0, colon));
    const std::string value = trimmed(line.substr(colon + 1));
    if (key == "model name" && !model) {
      h.cpu_model = value;
      model = true;
    } else if (key == "flags" && !flags) {
      std::istringstream words(value);
      for (std::string w; words >> w;) {
        h.avx2 |= w == "avx2";
        h.avx512f |= w == "avx512f";
      }
      flags = true;
    }
  }
  return h;
}

HostInfo host_info() {
  std::ifstream file("/proc/cpuinfo");
  std::ostringstream text;
  if (file) text << file.rdbuf();
  // The CPUs this process may run on (a job scheduler's or container's share),
  // not every CPU of the machine.
  cpu_set_t set;
  CPU_ZERO(&set);
  const unsigned cpus = sched_getaffinity(0, sizeof set, &set) == 0
                            ? unsigned(CPU_COUNT(&set))
                            : std::thread::hardware_concurrency();
  return host_from_cpuinfo(text.str(), cpus);
}

std::string host_description(const HostInfo& h) {
  std::string out = h.cpu_model.empty() ? "unknown CPU" : h.cpu_model;
  out += ", " + std::to_string(h.logical_cpus) + " logical CPU" + (h.logical_cpus == 1 ? "" : "s");
  if (h.avx2 || h.avx512f) {
    out += ",";
    if (h.avx2) out += " AVX2";
    if (h.avx512f) out += " AVX-512F";
  }
  return out;
}

}  // namespace shafts
