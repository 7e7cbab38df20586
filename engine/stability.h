// The stability suite (issue 7 §1): stiff and extreme cases, each rendered by
// every shafts method and checked: finite everywhere, non-negative radiance,
// no validation message, and error against the ray-marched reference of the
// same case within a stated bound. The same list feeds the GPU test
// (tests/stability_test.cpp) and `shafts stability`, which writes the table
// in bench/results/stability.md.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "engine/frame.h"

namespace shafts {

class Renderer;

struct StabilityCase {
  std::string name;
  std::string scene;                       // file under scenes/, or "" for the sky alone
  std::function<void(FrameSpec&)> modify;  // applied after the scene and the small default size
  bool slow = false;                       // only in the full table, not in the test suite
  // Largest relative RMSE (linear radiance, whole image) of a slice method
  // against the ray-marched reference of the same case; stated per case.
  double bound = 0.5;
  // Methods measured over the bound in this case, and why: known defects (or,
  // for 1-2 slices through the whole view volume, the baseline's nature),
  // listed so the suite stays green while saying so. The test asserts they are
  // still over the bound, so an entry must go when its defect is fixed.
  std::vector<std::string> known_over_bound;
  std::string known_reason;
};

std::vector<StabilityCase> stability_cases();

struct StabilityResult {
  std::string case_name, method;
  bool finite = true, non_negative = true;
  int validation_messages = 0;
  double rel_rmse = 0;  // against the reference ray march of the same case
  double wall_ms = 0;
  std::string error;  // a refused case: the message (then nothing was rendered)
  bool ok(double bound) const {
    return error.empty() && finite && non_negative && validation_messages == 0 && rel_rmse <= bound;
  }
};

// Renders one case with every method (and the reference). `scenes_dir` holds
// the sample scenes.
std::vector<StabilityResult> run_stability_case(Renderer& r, const StabilityCase& c,
                                                const std::string& scenes_dir);

// Problems that make a frame meaningless, found before anything is rendered
// (e.g. the camera under the terrain): empty when the spec is fine.
std::string frame_spec_problem(const FrameSpec& spec);

int run_stability_command(const std::vector<std::string>& args);

}  // namespace shafts
