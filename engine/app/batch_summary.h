// The end of a sweep (`shafts batch ... --summary`): one table and one picture of an
// output folder, made from the records alone, so that it can be rebuilt at any time
// (`shafts batch -o OUTDIR --summary`, for example after a Slurm array's tasks):
//  - summary.csv and summary.json: one row per image (its record NAME.json) or failed
//    item (its failure record NAME.failed.json), with the settings that vary between
//    them, the frame's values, wall and per-pass GPU ms, device and commit, or the error;
//  - contact_sheet.png: the images' PNGs as a grid of labelled thumbnails
//    (engine/app/contact_sheet.py, with python3-matplotlib).
// The files are written atomically; the same records give the same bytes.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace shafts {

// What became of one item of a batch: `error` ("" when it rendered) is its
// one-line problem.
struct BatchOutcome {
  std::string name;      // the image's file stem
  std::string scene;     // as the batch opened it
  std::string manifest;  // "" when given directly
  nlohmann::json settings;
  std::string error;
};

// Keeps the folder's records saying the latest outcome of the item: a failure
// writes NAME.failed.json (and removes NAME.json, which describes an image that
// is not current); a render removes NAME.failed.json. Returns a problem to
// report, or "".
std::string record_outcome(const std::filesystem::path& out, const BatchOutcome& outcome);

struct BatchSummary {
  std::vector<std::string> keys;     // the settings that vary, in the image name's order
  std::vector<nlohmann::json> rows;  // one record per image, sorted by scene and settings
  size_t rendered = 0, failed = 0;
};

// The records of `out` (every NAME.json and NAME.failed.json with a name and
// settings; an image with both counts once, by its later record). Throws when
// `out` cannot be read.
BatchSummary read_batch_summary(const std::filesystem::path& out);
std::string summary_csv(const BatchSummary& s);
nlohmann::json summary_json(const BatchSummary& s);

// Writes summary.csv, summary.json and contact_sheet.png into `out` and says so
// on stdout (the contact sheet where python3 has matplotlib; a line on stderr
// when it has not).
void write_batch_summary(const std::filesystem::path& out);

}  // namespace shafts
