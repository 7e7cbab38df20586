#include "engine/core/host.h"

#include <gtest/gtest.h>

namespace shafts {
namespace {

TEST(Host, TakesTheFirstProcessorsModelAndFlags) {
  const std::string cpuinfo =
      "processor\t: 0\nvendor_id\t: AuthenticAMD\nmodel name\t: AMD EPYC 9654 96-Core "
      "Processor  \nflags\t\t: fpu sse2 avx avx2 avx512f avx512bw\n\n"
      "processor\t: 1\nmodel name\t: Other\nflags\t\t: fpu\n";
  const HostInfo h = host_from_cpuinfo(cpuinfo, 2);
  EXPECT_EQ(h.cpu_model, "AMD EPYC 9654 96-Core Processor");
  EXPECT_TRUE(h.avx2);
  EXPECT_TRUE(h.avx512f);
  EXPECT_EQ(host_description(h), "AMD EPYC 9654 96-Core Processor, 2 logical CPUs, AVX2 AVX-512F");
}

TEST(Host, FlagsAreWholeWordsAndMissingFieldsSaySo) {
  // avx512 feature names that merely start like avx512f, and no avx2 at all.
  const HostInfo h = host_from_cpuinfo("flags : sse4_2 avx avx512fp16 avx2x\n", 1);
  EXPECT_FALSE(h.avx2);
  EXPECT_FALSE(h.avx512f);
  EXPECT_EQ(host_description(h), "unknown CPU, 1 logical CPU");
  EXPECT_EQ(host_description(host_from_cpuinfo("", 4)), "unknown CPU, 4 logical CPUs");
}

TEST(Host, ThisMachineHasAtLeastOneCpu) { EXPECT_GE(host_info().logical_cpus, 1u); }

}  // namespace
}  // namespace shafts
