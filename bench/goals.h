// The bench's goals: the targets of "fast and right by default" on this
// machine (targets, not tests: the bench never fails on them). Each says the
// measured value, met or missed and by how much (the factor between value
// and target), or "not measured in this run" when the run lacks the
// configuration, resolution or reference the goal is defined with.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "bench/measure.h"

namespace shafts {

struct GoalChecks {
  std::string markdown;                           // the report's "Goals" section
  nlohmann::json json = nlohmann::json::array();  // results.json's "goals"
};

GoalChecks check_goals(const BenchRun& run);

}  // namespace shafts
