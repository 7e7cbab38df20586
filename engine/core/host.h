// The machine a measurement ran on, for the bench's and the stability
// suite's reports. On lavapipe the "device" is this CPU: its model, its
// core count and its vector width set every time, and the Vulkan device
// name (llvmpipe, "256 bits") is the same on machines that differ 2x in
// speed, so a report without the CPU cannot be compared with another.
#pragma once
#include <string>

namespace shafts {

struct HostInfo {
  std::string cpu_model;  // /proc/cpuinfo's "model name"; empty where unknown
  unsigned logical_cpus = 0;
  bool avx2 = false, avx512f = false;  // the widest x86 vector units llvmpipe may use
};

// From the text of /proc/cpuinfo (the first processor's fields) and the
// number of logical CPUs the process may run on.
HostInfo host_from_cpuinfo(const std::string& cpuinfo, unsigned logical_cpus);
// This machine's (empty model and no flags where /proc/cpuinfo cannot be read).
HostInfo host_info();
// One line: "AMD EPYC, 2 logical CPUs, AVX2 AVX-512F".
std::string host_description(const HostInfo& h);

}  // namespace shafts
