// shafts_doc_tables NAME: prints the Markdown table NAME that the documents
// hold between `<!-- generated: NAME -->` and `<!-- end: NAME -->`, from the
// lists the program itself reads: the settings registry (engine/app/settings.h),
// the batch's manifest keys and the scene loader's fields (scene_fields()).
// .ci/doc-tables splices the tables into the files and checks them. A tool
// built beside the tests rather than a command of `shafts`, so that the
// installed program and its help hold nothing that only the docs need.
#include <algorithm>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "engine/app/batch.h"
#include "engine/app/cli.h"
#include "engine/app/settings.h"
#include "engine/scene/scene.h"

namespace shafts {
namespace {

// A table cell: `|` would end the cell, and a line break the row.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string code(const std::string& text) { return text.empty() ? "" : "`" + cell(text) + "`"; }

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  std::string markdown() const {
    auto row = [](const std::vector<std::string>& cells) {
      std::string line = "|";
      for (const std::string& c : cells) line += " " + c + " |";
      return line + "\n";
    };
    std::string out = row(header);
    out += row(std::vector<std::string>(header.size(), "---"));
    for (const auto& r : rows) out += row(r);
    return out;
  }
};

const Setting* setting_of_option(const std::string& option) {
  for (const Setting& s : frame_settings())
    if (option == s.option) return &s;
  return nullptr;
}

// The options `render`, `graph` and `view` take from the registry, with the
// device's, in the order their help lists them.
Table frame_options() {
  cli::Command c{"render", "", "", 0, {}, {}};
  SettingValues values;
  DeviceOptions device;
  add_frame_options(c, values, device);
  Table t{{"Option", "Meaning", "Default", "Scene sets it", "Batch key"}, {}};
  for (const cli::Option& o : c.options) {
    const Setting* s = setting_of_option(o.name);
    t.rows.push_back({code(o.name + (o.value_name.empty() ? "" : " " + o.value_name)), cell(o.help),
                      cell(o.default_text), s && s->scene ? "yes" : "",
                      s ? code(s->batch.key) : ""});
  }
  return t;
}

Table batch_keys() {
  Table t{{"Key", "Each value", "As the option", "Image name part"}, {}};
  for (const BatchKeyText& k : batch_key_texts()) {
    std::string options;  // "--width --height": each in its own code span
    for (size_t at = 0; at < k.option.size();) {
      const size_t end = std::min(k.option.find(' ', at), k.option.size());
      options += (options.empty() ? "" : " and ") + code(k.option.substr(at, end - at));
      at = end + 1;
    }
    t.rows.push_back({code(k.key), cell(k.value), options, code(k.name_part)});
  }
  return t;
}

Table bench_sweeps() {
  Table t{{"Option", "Meaning", "Default", "Sweeps"}, {}};
  for (const Setting& s : frame_settings()) {
    if (!*s.sweep.option) continue;
    t.rows.push_back({code(std::string(s.sweep.option) + " " + s.sweep.value_name),
                      cell(s.sweep.help), cell(s.sweep.default_text), code(s.option)});
  }
  return t;
}

Table scene_render_fields() {
  Table t{{"Object", "Field", "Value", "Meaning"}, {}};
  for (const SceneField& f : scene_fields())
    t.rows.push_back({code(f.object), code(f.name), cell(f.value), cell(f.meaning)});
  return t;
}

const std::map<std::string, std::function<Table()>>& tables() {
  static const std::map<std::string, std::function<Table()>> t = {
      {"frame-options", frame_options},
      {"batch-keys", batch_keys},
      {"bench-sweeps", bench_sweeps},
      {"scene-render-fields", scene_render_fields},
  };
  return t;
}

}  // namespace
}  // namespace shafts

int main(int argc, char** argv) {
  using namespace shafts;
  auto it = argc == 2 ? tables().find(argv[1]) : tables().end();
  if (it == tables().end()) {
    std::cerr << "usage: shafts_doc_tables NAME  (NAME:";
    for (const auto& [name, make] : tables()) std::cerr << " " << name;
    std::cerr << ")\n";
    return 2;
  }
  std::cout << it->second().markdown();
  return 0;
}
