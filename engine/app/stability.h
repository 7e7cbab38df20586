// The stability suite: stiff and extreme cases, each rendered by
// every shafts method and checked: finite everywhere, non-negative radiance,
// no validation message, and error against the ray-marched reference of the
// same case within a stated bound. The same list feeds the GPU test
// (tests/stability_test.cpp) and `shafts stability`, which writes the table
// in bench/results/stability.md.
#pragma once
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "engine/frame/frame.h"

namespace shafts {

class Renderer;

// The largest relative RMSE (linear radiance, whole image) against the
// ray-marched reference of the same case (512 steps) that a method may show,
// per method family: the paper's slices (subtract; subtract32 is the same
// slices summed in fp32, and has its own bound only where stated), the
// full-volume baseline, the 128-step ray march, the froxel grid and epipolar sampling. NaN: not
// stated (the test requires every case to state every family).
struct StabilityBounds {
  double subtract = NAN;
  double fullvolume = NAN;
  double raymarch = NAN;
  double subtract32 = NAN;  // NaN: the subtract bound
  // The froxel grid at its default depth (passes/froxel.h); stated per case
  // in one table at the end of stability_cases.
  double froxel = NAN;
  // The epipolar method at its default samples (passes/epipolar.h); stated
  // per case in one table at the end of stability_cases, as the froxels'.
  double epipolar = NAN;
  double of(const std::string& method) const;
};

struct StabilityCase {
  std::string name;
  std::string scene;                       // file under scenes/, or "" for the sky alone
  std::function<void(FrameSpec&)> modify;  // applied after the scene and the small default size
  bool slow = false;                       // only in the full table, not in the test suite
  // Stated at the case, with where the numbers come from (measured on
  // lavapipe, `shafts stability`).
  StabilityBounds bounds;
  // What the case's name claims about its frame (e.g. the sun exactly behind
  // the camera), checked on the modified spec before anything is rendered:
  // empty when it holds, else what is wrong. Null: nothing to check.
  std::function<std::string(const FrameSpec&)> check;
  // The shielded volume is empty (no view ray can cross a shadow): the test
  // requires every method but fullvolume to match the frame without the
  // shafts pass (StabilityResult::rel_diff_unshadowed) within rounding, and
  // the slice methods to draw no slice.
  bool empty_shielded_volume = false;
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
  // The largest error of any pixel and channel, max |image - reference|, over
  // the reference's largest value: where RMSE averages a bad spot away.
  double max_rel_error = 0;
  double wall_ms = 0;
  // The shafts pass as the renderer reports it (RenderResult): whether the
  // frame had it, the slices' coverage of the view volume, the slices drawn.
  bool shafts = false;
  double coverage = 0;
  uint32_t slices = 0;
  // The relative RMSE against the same frame without the shafts pass, and
  // the reference's (the shafts' whole effect on the image: an error near it
  // means the method does little better than no shafts at all).
  double rel_diff_unshadowed = NAN, reference_vs_unshadowed = NAN;
  std::string error;         // a refused case: the message (then nothing was rendered)
  std::string case_problem;  // StabilityCase::check failed: the case is not what it says
  bool ok(double bound) const {
    return error.empty() && case_problem.empty() && finite && non_negative &&
           validation_messages == 0 && rel_rmse <= bound;
  }
};

// Renders one case with every method (and the reference). `scenes_dir` holds
// the sample scenes.
std::vector<StabilityResult> run_stability_case(Renderer& r, const StabilityCase& c,
                                                const std::string& scenes_dir);

int run_stability_command(const std::vector<std::string>& args);

}  // namespace shafts
