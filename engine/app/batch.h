// `shafts batch SCENES... -o OUTDIR`: renders many scenes, and the variants of
// them that manifest files list (a cartesian product of settings per
// manifest), into one directory: NAME.exr, NAME.png and NAME.json per image,
// the JSON record naming every setting, the per-pass times, the device, the
// commit and the hashes of the input files.
//
// - An image whose record shows the same settings, the same input-file
//   contents and the same commit is up to date and skipped (--force redoes
//   it). The record is removed before and written after the images, so an
//   interrupted render never looks up to date.
// - A bad scene fails its images only; the rest render, and the exit code is 1.
//   A bad manifest stops the batch before anything renders (also 1).
// - --shard I/N renders the items k with k mod N == I of the batch's stable
//   work list, so N machines given the same command cover it exactly once.
// - --jobs N renders on N threads, each with its own device.
// - A failed item leaves NAME.failed.json (its settings and one-line error)
//   instead of a record; --summary then tables the folder's records
//   (engine/app/batch_summary.h), and without SCENES only rebuilds that table.
// engine/app/README.md, "Batch rendering", has the manifest format and the exit codes.
#pragma once
#include <string>
#include <vector>

namespace shafts {

int run_batch(const std::vector<std::string>& args);

// A manifest's key as engine/app/README.md's table lists it (.ci/doc-tables),
// in the order the image name lists them.
struct BatchKeyText {
  std::string key;        // "sun_altitude"
  std::string value;      // what each value must be: "a number in [-90, 90]"
  std::string option;     // the `render` options of its settings, space-separated
  std::string name_part;  // the image name's prefix for the value: "alt"; "" none
};
std::vector<BatchKeyText> batch_key_texts();

}  // namespace shafts
