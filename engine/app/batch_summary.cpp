#include "engine/app/batch_summary.h"

#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <sstream>

#include "engine/app/batch.h"
#include "engine/app/source_tree.h"
#include "engine/core/image_io.h"
#include "engine/core/text.h"
#include "git_commit.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFailedSuffix = ".failed.json";

std::string utc_now() {
  std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::optional<std::string> read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return std::nullopt;
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  write_file_atomically(
      p, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
      "batch");
}

bool is_failure(const json& record) { return record.contains("error"); }

// Of two records of one image, the one written last says what became of it
// (time stamps are to the second: at a tie, a render beats a failure).
bool supersedes(const json& a, const json& b) {
  const std::string ta = a.value("time", ""), tb = b.value("time", "");
  if (ta != tb) return ta > tb;
  return !is_failure(a) && is_failure(b);
}

// The settings in the order the image name lists them (the manifest's keys,
// size as width and height), then any other the records hold, by name.
std::vector<std::string> setting_order(const std::vector<json>& rows) {
  std::vector<std::string> order;
  for (const BatchKeyText& k : batch_key_texts())
    if (k.key != "size") order.push_back(k.key);
  std::set<std::string> extra;
  for (const json& r : rows)
    for (auto it = r["settings"].begin(); it != r["settings"].end(); ++it)
      if (std::find(order.begin(), order.end(), it.key()) == order.end()) extra.insert(it.key());
  order.insert(order.end(), extra.begin(), extra.end());
  return order;
}

json setting_of(const json& record, const std::string& key) {
  return record["settings"].value(key, json());
}

// A CSV cell's text: strings as they are, whole numbers without ".0", other
// numbers as JSON writes them (the shortest text that reads back the same),
// lists space-separated, null empty.
std::string cell_text(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_array()) {
    std::string s;
    for (const json& x : v) s += (s.empty() ? "" : " ") + cell_text(x);
    return s;
  }
  if (v.is_number_float() && v.get<double>() == std::floor(v.get<double>()) &&
      std::abs(v.get<double>()) < 1e15)
    return std::to_string(int64_t(v.get<double>()));
  return v.dump();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// The frame's values as columns "frame.sun.altitude_deg", in the record's order.
void flatten(const json& v, const std::string& prefix,
             std::vector<std::pair<std::string, json>>& out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it)
      flatten(it.value(), prefix + "." + it.key(), out);
    return;
  }
  out.emplace_back(prefix, v);
}

// One row's cells by column name.
std::map<std::string, std::string> csv_row(const BatchSummary& s, const json& r) {
  std::map<std::string, std::string> cells;
  cells["name"] = r.value("name", "");
  cells["status"] = is_failure(r) ? "failed" : "rendered";
  cells["scene"] = r.value("scene", "");
  for (const std::string& k : s.keys) cells[k] = cell_text(setting_of(r, k));
  cells["commit"] = r.value("commit", "");
  if (is_failure(r)) {
    cells["error"] = r.value("error", "");
    return cells;
  }
  cells["wall_ms"] = cell_text(r.value("wall_ms", json()));
  cells["gpu_ms"] = cell_text(r.value("gpu_ms", json()));
  // A pass that runs more than once in a frame: its times summed.
  std::map<std::string, double> pass_ms;
  for (const json& p : r.value("pass_ms", json::array()))
    pass_ms["gpu_ms." + p.value("pass", std::string("?"))] += p.value("ms", 0.0);
  for (const auto& [pass, ms] : pass_ms) cells[pass] = json(ms).dump();
  std::vector<std::pair<std::string, json>> frame;
  flatten(r.value("frame", json::object()), "frame", frame);
  for (const auto& [column, v] : frame) cells[column] = cell_text(v);
  const json device = r.value("device", json::object());
  cells["device"] = device.value("name", "");
  cells["driver"] = device.value("driver", "");
  return cells;
}

// The measured columns in the order the records list them: wall and GPU ms,
// each pass (in the frame's order), then the frame's values.
std::vector<std::string> measured_columns(const BatchSummary& s) {
  std::vector<std::string> columns = {"wall_ms", "gpu_ms"}, frame;
  auto add = [](std::vector<std::string>& to, const std::string& c) {
    if (std::find(to.begin(), to.end(), c) == to.end()) to.push_back(c);
  };
  for (const json& r : s.rows) {
    if (is_failure(r)) continue;
    for (const json& p : r.value("pass_ms", json::array()))
      add(columns, "gpu_ms." + p.value("pass", std::string("?")));
    std::vector<std::pair<std::string, json>> values;
    flatten(r.value("frame", json::object()), "frame", values);
    for (const auto& [column, v] : values) add(frame, column);
  }
  columns.insert(columns.end(), frame.begin(), frame.end());
  return columns;
}

}  // namespace

std::string record_outcome(const fs::path& out, const BatchOutcome& o) {
  const fs::path failed = out / (o.name + kFailedSuffix);
  std::error_code ec;
  if (o.error.empty()) {
    fs::remove(failed, ec);
    return ec ? failed.string() + ": cannot remove: " + ec.message() : "";
  }
  const json rec = {
      {"name", o.name},
      {"scene", o.scene},
      {"manifest", o.manifest.empty() ? json(nullptr) : json(o.manifest)},
      {"settings", o.settings},
      {"error", one_line(o.error)},
      {"commit", SHAFTS_GIT_COMMIT},
      {"version", SHAFTS_VERSION},
      {"time", utc_now()},
  };
  try {
    write_text(failed, rec.dump(2) + "\n");
  } catch (const std::exception& e) {
    return e.what();
  }
  fs::remove(out / (o.name + ".json"), ec);
  return ec ? (out / (o.name + ".json")).string() + ": cannot remove: " + ec.message() : "";
}

BatchSummary read_batch_summary(const fs::path& out) {
  std::error_code ec;
  if (!fs::is_directory(out, ec))
    throw std::runtime_error(out.string() + ": not a folder (the batch's -o OUTDIR)");
  std::map<std::string, json> by_name;
  for (const fs::directory_entry& e : fs::directory_iterator(out)) {
    const std::string file = e.path().filename().string();
    if (!e.is_regular_file() || e.path().extension() != ".json" || file == "summary.json") continue;
    std::optional<std::string> text = read_text(e.path());
    if (!text) continue;
    json r = json::parse(*text, nullptr, false);
    if (r.is_discarded() || !r.is_object() || !r.contains("name") || !r["name"].is_string() ||
        !r.contains("settings") || !r["settings"].is_object())
      continue;
    // Only a record under its own name: NAME.json, or NAME.failed.json for a failure.
    const std::string name = r["name"].get<std::string>();
    if (file != name + (is_failure(r) ? kFailedSuffix : ".json")) continue;
    auto [it, fresh] = by_name.emplace(name, r);
    if (!fresh && supersedes(r, it->second)) it->second = std::move(r);
  }
  BatchSummary s;
  for (auto& [name, r] : by_name) s.rows.push_back(std::move(r));
  const std::vector<std::string> order = setting_order(s.rows);
  for (const std::string& k : order)
    for (const json& r : s.rows)
      if (setting_of(r, k) != setting_of(s.rows.front(), k)) {
        s.keys.push_back(k);
        break;
      }
  // By scene, then by each setting in the name's order (numbers as numbers),
  // then by name: the manifest's order where its lists are in ascending order.
  auto sort_key = [&](const json& r) {
    json k = json::array({r.value("scene", "")});
    for (const std::string& key : order) k.push_back(setting_of(r, key));
    k.push_back(r["name"]);
    return k;
  };
  std::sort(s.rows.begin(), s.rows.end(),
            [&](const json& a, const json& b) { return sort_key(a) < sort_key(b); });
  for (const json& r : s.rows) ++(is_failure(r) ? s.failed : s.rendered);
  return s;
}

std::string summary_csv(const BatchSummary& s) {
  std::vector<std::string> columns = {"name", "status", "scene"};
  columns.insert(columns.end(), s.keys.begin(), s.keys.end());
  const std::vector<std::string> measured = measured_columns(s);
  columns.insert(columns.end(), measured.begin(), measured.end());
  // error last: it is the one long cell.
  for (const char* c : {"device", "driver", "commit", "error"}) columns.push_back(c);
  std::string csv;
  for (size_t i = 0; i < columns.size(); ++i) csv += (i ? "," : "") + csv_field(columns[i]);
  csv += "\n";
  for (const json& r : s.rows) {
    const std::map<std::string, std::string> row = csv_row(s, r);
    for (size_t i = 0; i < columns.size(); ++i) {
      auto it = row.find(columns[i]);
      csv += (i ? "," : "") + csv_field(it == row.end() ? "" : it->second);
    }
    csv += "\n";
  }
  return csv;
}

json summary_json(const BatchSummary& s) {
  json images = json::array();
  for (const json& r : s.rows) {
    json image = {{"name", r["name"]},
                  {"status", is_failure(r) ? "failed" : "rendered"},
                  {"scene", r.value("scene", json())},
                  {"manifest", r.value("manifest", json())},
                  {"settings", r["settings"]},
                  {"commit", r.value("commit", json())},
                  {"time", r.value("time", json())}};
    if (is_failure(r)) {
      image["error"] = r["error"];
    } else {
      for (const char* field : {"frame", "wall_ms", "gpu_ms", "pass_ms", "device", "files"})
        image[field] = r.value(field, json());
    }
    images.push_back(std::move(image));
  }
  return {{"keys", s.keys}, {"rendered", s.rendered}, {"failed", s.failed}, {"images", images}};
}

namespace {

std::string shell_quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// engine/app/contact_sheet.py from the working directory (the repository
// root), else from the installed data or the source tree; `python3` first,
// then Debian's own interpreter, which has python3-matplotlib even where
// another python3 comes first on PATH. The script exits 3 without matplotlib.
bool draw_contact_sheet(const fs::path& summary, const fs::path& png) {
  const std::string script = find_data_file("engine/app/contact_sheet.py")
                                 .value_or("engine/app/contact_sheet.py")
                                 .string();
  const std::string tail = " " + shell_quoted(script) + " " + shell_quoted(summary.string()) + " " +
                           shell_quoted(png.string());
  for (const char* python : {"python3", "/usr/bin/python3"}) {
    const std::string py = python;
    int status =
        std::system(("command -v " + py + " >/dev/null 2>&1 || exit 127; " + py + tail).c_str());
    if (status == 0) return true;
    if (!WIFEXITED(status) || (WEXITSTATUS(status) != 3 && WEXITSTATUS(status) != 127)) {
      std::cerr << "shafts batch: no contact sheet (" << script << " failed)\n";
      return false;
    }
  }
  std::cerr << "shafts batch: no contact sheet (needs python3 with matplotlib: apt-get install "
               "python3-matplotlib)\n";
  return false;
}

}  // namespace

void write_batch_summary(const fs::path& out) {
  const BatchSummary s = read_batch_summary(out);
  write_text(out / "summary.csv", summary_csv(s));
  write_text(out / "summary.json", summary_json(s).dump(2) + "\n");
  // A sheet is of the summary beside it or is not there.
  std::error_code ec;
  fs::remove(out / "contact_sheet.png", ec);
  // Past a thousand thumbnails a sheet is too large to draw or to read.
  constexpr size_t kMaxSheetImages = 1024;
  if (s.rows.size() > kMaxSheetImages)
    std::cerr << "shafts batch: no contact sheet (" << s.rows.size() << " images; one sheet shows "
              << kMaxSheetImages << " at most)\n";
  const bool sheet = s.rendered > 0 && s.rows.size() <= kMaxSheetImages &&
                     draw_contact_sheet(out / "summary.json", out / "contact_sheet.png");
  std::cout << "shafts batch: summary of " << s.rows.size() << " image"
            << (s.rows.size() == 1 ? "" : "s") << " (" << s.rendered << " rendered, " << s.failed
            << " failed): " << (out / "summary.csv").string() << ", "
            << (out / "summary.json").string()
            << (sheet ? ", " + (out / "contact_sheet.png").string() : std::string()) << "\n"
            << std::flush;
}

}  // namespace shafts
