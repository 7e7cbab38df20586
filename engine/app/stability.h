// The stability suite: stiff and extreme cases, each rendered by
// every shafts method and checked: finite everywhere, non-negative radiance,
// no validation message, and error against the ray-marched reference of the
// same case within a stated bound. The cases and their bounds, each with its
// reason, are data: engine/app/stability_cases.json (installed under
// share/shafts, found as engine/app/source_tree.h says); how each case
// changes its scene's frame (its setup) is code, in engine/app/stability.cpp.
// The same list feeds the GPU test (tests/stability_test.cpp) and `shafts
// stability`, which writes the table in bench/results/stability.md.
#pragma once
#include <cmath>
#include <filesystem>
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
  double froxel = NAN;      // the froxel grid at its default depth (passes/froxel.h)
  double epipolar = NAN;    // the epipolar method at its default samples (passes/epipolar.h)
  double of(const std::string& method) const;
};

struct StabilityCase {
  std::string name;
  std::string scene;                       // file under scenes/, or "" for the sky alone
  std::function<void(FrameSpec&)> modify;  // applied after the scene and the small default size
  bool slow = false;                       // only in the full table, not in the test suite
  // Stated in the cases' file, each with where it comes from (measured on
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

// The cases' file, relative to the data root (engine/app/source_tree.h).
inline constexpr const char* kStabilityCasesFile = "engine/app/stability_cases.json";

// The cases of `file`, in its order. A file that is not as the cases' file
// is (not JSON, an unknown key, a missing field, a value of the wrong type, a
// bound that is not a positive number, an unknown setup or method family)
// throws std::runtime_error naming the file, the case and the field.
std::vector<StabilityCase> load_stability_cases(const std::filesystem::path& file);

// The cases of kStabilityCasesFile where find_data_file finds it.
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
