// `shafts batch SCENES... -o OUTDIR`: renders many scenes, and the variants of
// them that manifest files list (a cartesian product of settings per
// manifest), into one directory: NAME.exr, NAME.png and NAME.json per image,
// the JSON record naming every setting, the per-pass times, the device, the
// commit and the hashes of the input files.
//
// - An image whose record shows the same settings, the same input-file
//   contents and the same commit is up to date and skipped (--force redoes
//   it). The record is removed before and written after the images, so an
//   interrupted render never looks up to date; it holds the images' SHA-256.
// - Each image is rendered under a lock file (NAME.lock, flock), so batch
//   processes sharing OUTDIR never write one image at once; one that finds
//   an image up to date once it has its lock counts it up to date.
// - A bad scene fails its images only; the rest render, and the exit code is 1.
//   A bad manifest stops the batch before anything renders (also 1), and so
//   does one of more than 2^40 images.
// - --shard I/N renders the items k with k mod N == I of the batch's stable
//   work list, so N machines given the same command cover it exactly once.
//   Item k is computed from k (unless two items could share a name), so a
//   shard costs only its own items.
// - --jobs N renders on N threads, each with its own device.
// - A failed item leaves NAME.failed.json (its settings and one-line error)
//   instead of a record; --summary then tables the folder's records
//   (engine/app/batch_summary.h), and without SCENES only rebuilds that table.
// engine/app/README.md, "Batch rendering", has the manifest format and the exit codes.
#pragma once
#include <cstdint>
#include <optional>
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

// The work list of `shafts batch INPUTS... [--width W] [--height H] --shard I/N
// --list`, without the up-to-date states: items k with k mod N == I, in order.
// Throws std::runtime_error with the line batch prints for a bad manifest.
struct BatchListItem {
  std::string name, scene;
  std::string settings;  // the request, as JSON
};
struct BatchList {
  uint64_t size = 0;  // of the whole list
  bool lazy = false;  // item k computed from k, not the list made at once
  std::vector<BatchListItem> items;
};
BatchList batch_list(const std::vector<std::string>& inputs, std::optional<uint32_t> width,
                     std::optional<uint32_t> height, uint64_t shard = 0, uint64_t shards = 1);

}  // namespace shafts
