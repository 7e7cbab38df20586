// `shafts bench`: renders configurations (scene x settings) for a number of
// frames and reports per-pass GPU times (timestamp queries) and wall-clock
// frame times as median with min and max, plus the machine it ran on. It
// measures; it never fails on speed.
#pragma once
#include <string>
#include <vector>

namespace shafts {

int run_bench(const std::vector<std::string>& args);

}  // namespace shafts
