#include "engine/app/batch.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <future>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "engine/app/batch_summary.h"
#include "engine/app/cli.h"
#include "engine/app/settings.h"
#include "engine/app/sha256.h"
#include "engine/core/text.h"
#include "engine/frame/frame_settings.h"
#include "engine/frame/renderer.h"
#include "engine/scene/scene.h"
#include "engine/scene/scene_limits.h"
#include "git_commit.h"

namespace shafts {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::optional<std::string> read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return std::nullopt;
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Every file the scene's image is made of: the files its loader read (the
// scene file, its buffers, its cloud volume), each with its SHA-256, null when
// unreadable. Named relative to the scene's directory, so that the record does
// not depend on where the batch runs. A scene that does not load has its own
// hash null, so it is never up to date: its render reports the problem.
json scene_inputs(const fs::path& scene) {
  std::vector<fs::path> files;
  try {
    files = load_scene(scene).files;
  } catch (const std::exception&) {
    return json::array({{{"file", scene.filename().string()}, {"sha256", nullptr}}});
  }
  const fs::path dir = scene.parent_path();
  json inputs = json::array();
  for (const fs::path& f : files) {
    std::optional<std::string> h = sha256_file(f);
    const fs::path name = dir.empty() ? f : f.lexically_relative(dir);
    inputs.push_back({{"file", name.string()}, {"sha256", h ? json(*h) : json(nullptr)}});
  }
  return inputs;
}

bool inputs_complete(const json& inputs) {
  for (const json& i : inputs)
    if (!i["sha256"].is_string() || i["sha256"].get<std::string>().empty()) return false;
  return true;
}

// --- Settings: the manifest's keys ------------------------------------------------

enum class KeyType { Int, Number, Choice, Size, ImageFormats };

struct Key {
  const char* name;
  KeyType type;
  double min = 0, max = 0;
  std::vector<std::string> choices;
  const char* token = "";  // prefix in the image name: "alt" -> valley_alt9
  int order = 0;           // BatchKey::order
};

// The registry's batch keys (engine/app/settings.h), and size, the
// manifest's "WxH" for width and height.
Key key_of(const Setting& s) {
  Key k{s.batch.key, KeyType::Int, s.min, s.max, {}, s.batch.name_part, s.batch.order};
  switch (s.type) {
    case SettingType::Int:
      return k;
    case SettingType::Number:
      k.type = KeyType::Number;
      return k;
    case SettingType::Choice:
      k.type = KeyType::Choice;
      k.choices = s.choices;
      return k;
    case SettingType::OnOff:
      k.type = KeyType::Choice;
      k.choices = {"off", "on"};
      return k;
    case SettingType::ImageFormat:
      k.type = KeyType::ImageFormats;
      return k;
    case SettingType::Switch:
    case SettingType::Vec3:
      break;
  }
  throw std::logic_error(std::string("setting ") + s.name + ": no batch key of its type");
}

// In the order the image name lists them and the product varies them (the
// last fastest). width, height and size make the name's WxH.
const std::vector<Key>& keys() {
  static const std::vector<Key> k = [] {
    std::vector<Key> out = {{"size", KeyType::Size, 1, kMaxRenderExtent, {}, "", 200}};
    for (const Setting& s : frame_settings())
      if (*s.batch.key) out.push_back(key_of(s));
    std::stable_sort(out.begin(), out.end(),
                     [](const Key& a, const Key& b) { return a.order < b.order; });
    return out;
  }();
  return k;
}

std::string key_list() {
  std::string s;
  for (const Key& k : keys()) s += (s.empty() ? "" : ", ") + std::string(k.name);
  return s;
}

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string number_text(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(int64_t(v));
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

// An image_format value, "NAME=FORMAT[,NAME=FORMAT...]", as pairs; throws
// cli::UsageError naming `field`.
std::vector<std::pair<std::string, std::string>> image_formats(const std::string& field,
                                                               const std::string& text) {
  return cli::parse_list(
      field, text, [&](const std::string& item) { return cli::parse_image_format(field, item); },
      /*allow_repeats=*/true);
}

// What a value of `key` must be, as its error message and engine/app/README.md's
// table of keys (batch_key_texts) say it.
std::string expected_text(const Key& key) {
  const std::string range = "[" + number_text(key.min) + ", " + number_text(key.max) + "]";
  switch (key.type) {
    case KeyType::Int:
      return "an integer in " + range;
    case KeyType::Number:
      return "a number in " + range;
    case KeyType::Choice: {
      std::string list;
      for (const auto& c : key.choices) list += (list.empty() ? "" : "|") + c;
      return "one of " + list;
    }
    case KeyType::Size:
      return "\"WxH\" with W and H in " + range;
    case KeyType::ImageFormats:
      return "\"NAME=FORMAT[,NAME=FORMAT...]\"";
  }
  return "";
}

// One value of `key`, checked; the settings it makes (size makes two).
json::object_t setting_value(const Key& key, const json& v, const std::string& where) {
  auto fail = [&] {
    throw InputError(where + ": expected " + expected_text(key) + ", got " + v.dump());
  };
  switch (key.type) {
    case KeyType::Int:
      if (!v.is_number() || !std::isfinite(v.get<double>()) ||
          v.get<double>() != std::floor(v.get<double>()) || v.get<double>() < key.min ||
          v.get<double>() > key.max)
        fail();
      return {{key.name, int64_t(v.get<double>())}};
    case KeyType::Number:
      if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < key.min ||
          v.get<double>() > key.max)
        fail();
      return {{key.name, v.get<double>()}};
    case KeyType::Choice: {
      if (!v.is_string() || std::find(key.choices.begin(), key.choices.end(),
                                      v.get<std::string>()) == key.choices.end())
        fail();
      return {{key.name, v}};
    }
    case KeyType::Size: {
      if (!v.is_string()) fail();
      const std::string s = v.get<std::string>();
      size_t x = s.find('x');
      if (x == std::string::npos) fail();
      int w = 0, h = 0;
      auto [pw, ew] = std::from_chars(s.data(), s.data() + x, w);
      auto [ph, eh] = std::from_chars(s.data() + x + 1, s.data() + s.size(), h);
      if (ew != std::errc() || pw != s.data() + x || eh != std::errc() ||
          ph != s.data() + s.size() || w < key.min || w > key.max || h < key.min || h > key.max)
        fail();
      return {{"width", w}, {"height", h}};
    }
    case KeyType::ImageFormats: {
      if (!v.is_string() || v.get<std::string>().empty()) fail();
      // The command line's comma lists, `where` (file and field) as the
      // option its errors name: an empty item is refused as such rather than
      // as a NAME=FORMAT of ''. A name given twice is passed on, as a
      // repeated `render --image-format` is.
      try {
        image_formats(where, v.get<std::string>());
      } catch (const cli::UsageError& e) {
        throw InputError(e.what());
      }
      return {{key.name, v}};
    }
  }
  return {};
}

// One key of a variant block: its values in the manifest's order, each as the
// settings it makes.
struct Axis {
  const Key* key;
  std::vector<json::object_t> values;
};

// A variants object, checked: its keys in key-table order, the digits of its
// cartesian product (the last varies fastest).
struct Block {
  std::vector<Axis> axes;
};

Block parse_block(const json& variants, const std::string& where) {
  if (!variants.is_object()) throw InputError(where + ": expected an object of setting lists");
  for (auto it = variants.begin(); it != variants.end(); ++it) {
    const Key* key = nullptr;
    for (const Key& k : keys())
      if (it.key() == k.name) key = &k;
    if (!key)
      throw InputError(where + "." + it.key() + ": unknown key (expected one of " + key_list() +
                       ")");
  }
  if (variants.contains("size") && (variants.contains("width") || variants.contains("height")))
    throw InputError(where + ".size: give either size or width/height, not both");
  Block block;
  for (const Key& key : keys()) {
    if (!variants.contains(key.name)) continue;
    const json& v = variants[key.name];
    const std::string at = where + "." + key.name;
    std::vector<json::object_t> values;
    if (v.is_array()) {
      if (v.empty()) throw InputError(at + ": is empty (the batch would have no images)");
      for (size_t i = 0; i < v.size(); ++i)
        values.push_back(setting_value(key, v[i], at + "[" + std::to_string(i) + "]"));
    } else {
      values.push_back(setting_value(key, v, at));
    }
    block.axes.push_back({&key, std::move(values)});
  }
  return block;
}

// The block's cartesian product, every combination at once (the work list
// when two of its items may share a name: see WorkList).
std::vector<json> expand_block(const Block& block) {
  std::vector<json> product = {json::object()};
  for (const Axis& axis : block.axes) {
    std::vector<json> next;
    for (const json& p : product)
      for (const json::object_t& add : axis.values) {
        json q = p;
        for (const auto& [k, x] : add) q[k] = x;
        next.push_back(std::move(q));
      }
    product = std::move(next);
  }
  return product;
}

// --- The work list ------------------------------------------------------------------

struct Item {
  fs::path scene;        // as the renderer opens it
  std::string manifest;  // the manifest that listed it; "" when given directly
  json settings;         // the request (besides the scene): what the record is compared on
  std::string name;      // output file stem
  json inputs;           // scene_inputs(scene)
  bool up_to_date = false;
};

struct Defaults {
  std::optional<uint32_t> width, height;
};

std::string stem_of(const fs::path& scene) {
  std::string s = scene.stem().string();
  for (char& c : s)
    if (!std::isalnum(uint8_t(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return s.empty() ? "scene" : s;
}

// The image name's part for one value of `key` (any key but size, width and
// height): "_alt5". Every part starts with '_'.
std::string name_part(const Key& key, const json& v) {
  std::string value = v.is_string() ? v.get<std::string>() : number_text(v.get<double>());
  if (key.type == KeyType::ImageFormats)  // file names without '=' and ','
    for (char& c : value) c = c == '=' ? '-' : c == ',' ? '+' : c;
  return "_" + std::string(key.token) + value;
}

// The image name's last part, its size: "_32x18", "_w32", "_h18"; "" when
// neither is set.
std::string size_part(const json* width, const json* height) {
  if (width && height)
    return "_" + std::to_string(width->get<int64_t>()) + "x" +
           std::to_string(height->get<int64_t>());
  if (width) return "_w" + std::to_string(width->get<int64_t>());
  if (height) return "_h" + std::to_string(height->get<int64_t>());
  return "";
}

bool is_size_key(const Key& k) {
  return k.type == KeyType::Size || std::string(k.name) == "width" ||
         std::string(k.name) == "height";
}

std::string image_name(const fs::path& scene, const json& s) {
  std::string name = stem_of(scene);
  for (const Key& k : keys())
    if (s.contains(k.name) && !is_size_key(k)) name += name_part(k, s[k.name]);
  auto field = [&](const char* f) { return s.contains(f) ? &s[f] : nullptr; };
  return name + size_part(field("width"), field("height"));
}

Item make_item(const fs::path& scene, const std::string& manifest, json settings,
               const Defaults& d) {
  if (d.width && !settings.contains("width")) settings["width"] = *d.width;
  if (d.height && !settings.contains("height")) settings["height"] = *d.height;
  Item it;
  it.scene = scene;
  it.manifest = manifest;
  it.name = image_name(scene, settings);
  it.settings = std::move(settings);
  return it;
}

// A manifest: {"scenes": [...], "variants": {...} or [{...}, ...]}, checked;
// scene paths relative to the manifest. Every problem is an InputError naming
// the file and the key.
struct Manifest {
  std::vector<fs::path> scenes;
  std::vector<Block> blocks;  // no variants: one block without keys
};

Manifest parse_manifest(const std::string& path) {
  std::optional<std::string> text = read_text(path);
  if (!text) throw InputError(path + ": file: cannot be read");
  json m = json::parse(*text, nullptr, false);
  if (m.is_discarded()) throw InputError(path + ": json: not valid JSON");
  if (!m.is_object()) throw InputError(path + ": json: expected an object");
  for (auto it = m.begin(); it != m.end(); ++it)
    if (it.key() != "scenes" && it.key() != "variants")
      throw InputError(path + ": " + it.key() + ": unknown key (expected scenes, variants)");
  if (!m.contains("scenes") || !m["scenes"].is_array() || m["scenes"].empty())
    throw InputError(path + ": scenes: expected a non-empty list of scene files");
  Manifest out;
  if (!m.contains("variants")) {
    out.blocks = {Block{}};
  } else if (m["variants"].is_array()) {
    if (m["variants"].empty()) throw InputError(path + ": variants: is empty");
    for (size_t i = 0; i < m["variants"].size(); ++i)
      out.blocks.push_back(
          parse_block(m["variants"][i], path + ": variants[" + std::to_string(i) + "]"));
  } else {
    out.blocks = {parse_block(m["variants"], path + ": variants")};
  }
  const fs::path dir = fs::path(path).parent_path();
  for (size_t i = 0; i < m["scenes"].size(); ++i) {
    const json& s = m["scenes"][i];
    if (!s.is_string() || s.get<std::string>().empty())
      throw InputError(path + ": scenes[" + std::to_string(i) + "]: expected a file name, got " +
                       s.dump());
    fs::path p(s.get<std::string>());
    if (p.is_relative()) p = dir / p;
    out.scenes.push_back(p);
  }
  return out;
}

// Every image of a manifest at once: its scenes x the union of its blocks'
// products.
std::vector<Item> read_manifest(const std::string& path, const Manifest& m, const Defaults& d) {
  std::vector<json> combos;
  for (const Block& b : m.blocks) {
    std::vector<json> c = expand_block(b);
    combos.insert(combos.end(), std::make_move_iterator(c.begin()),
                  std::make_move_iterator(c.end()));
  }
  std::vector<Item> items;
  for (const fs::path& p : m.scenes)
    for (const json& c : combos) items.push_back(make_item(p, path, c, d));
  return items;
}

// Drops repeats of the same image (same scene file, same settings); two
// different images with one name are an InputError.
std::vector<Item> dedupe(std::vector<Item> items) {
  std::vector<Item> out;
  std::map<std::string, size_t> by_name;
  for (Item& it : items) {
    auto [pos, fresh] = by_name.emplace(it.name, out.size());
    if (fresh) {
      out.push_back(std::move(it));
      continue;
    }
    const Item& first = out[pos->second];
    std::error_code e1, e2;
    bool same_file = fs::weakly_canonical(first.scene, e1) == fs::weakly_canonical(it.scene, e2);
    if (!same_file || first.settings != it.settings)
      throw InputError("output name '" + it.name + "' would be written for both " +
                       first.scene.string() + " and " + it.scene.string() +
                       " (rename one of the scene files)");
  }
  return out;
}

// --- The lazy work list -------------------------------------------------------------

// The most images one manifest, or one batch, may list: item numbers stay
// exact in a double (the progress line) and any shard of it is still a list.
constexpr uint64_t kMaxItems = uint64_t(1) << 40;

// a * b, or kMaxItems + 1 once it passes kMaxItems.
uint64_t capped_product(uint64_t a, uint64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > (kMaxItems + 1) / b ? kMaxItems + 1 : std::min(a * b, kMaxItems + 1);
}
uint64_t capped_sum(uint64_t a, uint64_t b) { return std::min(a + b, kMaxItems + 1); }

// `count`, computed again in floating point where it passed the cap.
std::string too_many(const std::string& what, long double count) {
  char n[64];
  std::snprintf(n, sizeof n, count < 1e30L ? "%.0Lf" : "%.3Lg", count);
  return what + ": " + n + " images, more than the " + std::to_string(kMaxItems) +
         " (2^40) one batch may list";
}

long double manifest_count(const Manifest& m) {
  long double per_scene = 0;
  for (const Block& b : m.blocks) {
    long double n = 1;
    for (const Axis& a : b.axes) n *= (long double)a.values.size();
    per_scene += n;
  }
  return per_scene * (long double)m.scenes.size();
}

uint64_t block_size(const Block& b) {
  uint64_t n = 1;
  for (const Axis& a : b.axes) n = capped_product(n, a.values.size());
  return n;
}

// The names a run of items can have, as a sequence of choices: each name is
// one string of every set, in order, concatenated (the scene's stem, a part
// per key, the size part). Each set sorted, for the prefix searches below.
using NameSets = std::vector<std::vector<std::string>>;

NameSets name_sets(const std::string& stem, const Block& b, const Defaults& d) {
  NameSets sets = {{stem}};
  const Axis *width = nullptr, *height = nullptr, *size = nullptr;
  for (const Axis& a : b.axes) {
    if (a.key->type == KeyType::Size) size = &a;
    if (std::string(a.key->name) == "width") width = &a;
    if (std::string(a.key->name) == "height") height = &a;
    if (is_size_key(*a.key)) continue;
    std::vector<std::string> parts;
    for (const json::object_t& v : a.values) parts.push_back(name_part(*a.key, v.at(a.key->name)));
    sets.push_back(std::move(parts));
  }
  // The size part's values: size's (width, height) pairs, or width x height,
  // each the manifest's or the default.
  auto field_values = [](const Axis* a, const char* field, std::optional<uint32_t> fallback) {
    std::vector<std::optional<json>> out;
    if (a)
      for (const json::object_t& v : a->values) out.push_back(json(v.at(field)));
    else
      out.push_back(fallback ? std::optional<json>(json(*fallback)) : std::nullopt);
    return out;
  };
  std::vector<std::string> sizes;
  if (size) {
    for (const json::object_t& v : size->values)
      sizes.push_back(size_part(&v.at("width"), &v.at("height")));
  } else {
    for (const std::optional<json>& w : field_values(width, "width", d.width))
      for (const std::optional<json>& h : field_values(height, "height", d.height))
        sizes.push_back(size_part(w ? &*w : nullptr, h ? &*h : nullptr));
  }
  if (!sizes.front().empty()) sets.push_back(std::move(sizes));
  for (std::vector<std::string>& s : sets) std::sort(s.begin(), s.end());
  return sets;
}

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

// Whether a name is one of `a`'s and one of `b`'s; with `same` (a and b the
// same sets), whether two different choices make one name. Walks both
// sequences along one name, one side ahead by `rest`; every string is
// non-empty, so a side that has ended while the other still has sets to
// choose from can make no common name.
bool names_meet(const NameSets& a, const NameSets& b, bool same) {
  struct State {
    size_t i, j;
    int ahead;  // 0 level, 1 a ahead by rest, 2 b ahead by rest
    std::string rest;
    bool diverged;
    auto tie() const { return std::tie(i, j, ahead, rest, diverged); }
    bool operator<(const State& o) const { return tie() < o.tie(); }
  };
  std::set<State> seen;
  std::vector<State> todo = {{0, 0, 0, "", !same}};
  auto push = [&](State s) {
    if (seen.insert(s).second) todo.push_back(std::move(s));
  };
  // From a side ahead by `rest`, the other side's choices from `set`.
  auto follow = [&](const std::vector<std::string>& set, const State& s, size_t i, size_t j,
                    int behind) {
    // Choices that are a prefix of rest: at most one per prefix length.
    for (size_t len = 1; len <= s.rest.size(); ++len)
      if (std::binary_search(set.begin(), set.end(), s.rest.substr(0, len)))
        push({i, j, len == s.rest.size() ? 0 : s.ahead, s.rest.substr(len), s.diverged});
    // Choices longer than rest that start with it: the other side is now ahead.
    for (auto it = std::upper_bound(set.begin(), set.end(), s.rest);
         it != set.end() && starts_with(*it, s.rest); ++it)
      push({i, j, behind, it->substr(s.rest.size()), s.diverged});
  };
  while (!todo.empty()) {
    State s = std::move(todo.back());
    todo.pop_back();
    if (s.ahead == 1) {
      if (s.j < b.size()) follow(b[s.j], s, s.i, s.j + 1, 2);
    } else if (s.ahead == 2) {
      if (s.i < a.size()) follow(a[s.i], s, s.i + 1, s.j, 1);
    } else if (s.i == a.size() || s.j == b.size()) {
      if (s.i == a.size() && s.j == b.size() && s.diverged) return true;
    } else if (!s.diverged) {
      // One sequence against itself, level and alike so far (so i == j): the
      // same choice stays alike; a different one that is a prefix of it, or
      // equal to it, sets them apart.
      const std::vector<std::string>& set = a[s.i];
      push({s.i + 1, s.j + 1, 0, "", false});
      for (size_t x = 0; x < set.size(); ++x)
        for (size_t y = x + 1; y < set.size() && starts_with(set[y], set[x]); ++y)
          push({s.i + 1, s.j + 1, set[y].size() == set[x].size() ? 0 : 2,
                set[y].substr(set[x].size()), true});
    } else {
      for (const std::string& x : a[s.i]) push({s.i + 1, s.j, 1, x, true});
    }
  }
  return false;
}

// A run of items: one scene of a manifest (or a scene given directly) with
// one of its variant blocks, items first .. first + count - 1.
struct Segment {
  fs::path scene;
  std::string manifest;
  size_t block;
  uint64_t first, count;
};

// The batch's work list: every argument's images in argument order, each
// manifest's scenes x variants in its order (each block's product, the last
// key fastest), repeats dropped. When no two items can have one name there
// are no repeats, and item k is computed from k alone (a mixed-radix number
// over its block's lists): a shard walks only its own items. Otherwise (a
// scene or a combination listed twice, or names that could collide) the list
// is made at once, as dedupe decides it.
struct WorkList {
  std::vector<Block> blocks;
  std::vector<Segment> segments;
  Defaults defaults;
  bool lazy = true;
  std::vector<Item> items;  // when not lazy
  uint64_t size = 0;
};

// Whether two of the list's items could have one name, from the name sets of
// its segments: only segments whose stems are equal, or one the other's
// prefix followed by '_', are compared.
bool names_may_collide(const WorkList& w) {
  std::vector<std::pair<std::string, size_t>> by_stem;  // (stem, segment)
  for (size_t s = 0; s < w.segments.size(); ++s)
    by_stem.push_back({stem_of(w.segments[s].scene), s});
  std::sort(by_stem.begin(), by_stem.end());
  std::map<std::pair<std::string, size_t>, NameSets> sets;  // per (stem, block)
  auto sets_of = [&](const std::pair<std::string, size_t>& e) -> const NameSets& {
    auto key = std::pair{e.first, w.segments[e.second].block};
    auto it = sets.find(key);
    if (it == sets.end())
      it = sets.emplace(key, name_sets(e.first, w.blocks[key.second], w.defaults)).first;
    return it->second;
  };
  std::set<size_t> blocks_checked;
  for (size_t x = 0; x < by_stem.size(); ++x) {
    const size_t block = w.segments[by_stem[x].second].block;
    if (blocks_checked.insert(block).second &&
        names_meet(sets_of(by_stem[x]), sets_of(by_stem[x]), true))
      return true;
    for (size_t y = x + 1; y < by_stem.size(); ++y) {
      const std::string &sx = by_stem[x].first, &sy = by_stem[y].first;
      if (sy != sx && !starts_with(sy, sx + "_")) {
        if (!starts_with(sy, sx)) break;  // sorted: no later stem starts with sx
        continue;
      }
      if (names_meet(sets_of(by_stem[x]), sets_of(by_stem[y]), false)) return true;
    }
  }
  return false;
}

WorkList work_list(const std::vector<std::string>& inputs, const Defaults& d) {
  WorkList w;
  w.defaults = d;
  std::vector<std::pair<std::string, Manifest>> manifests;
  for (const std::string& a : inputs) {
    if (fs::path(a).extension() != ".json") {
      w.blocks.push_back(Block{});
      w.segments.push_back({a, "", w.blocks.size() - 1, w.size, 1});
      w.size = capped_sum(w.size, 1);
      continue;
    }
    Manifest m = parse_manifest(a);
    const size_t first_block = w.blocks.size();
    uint64_t per_scene = 0;
    for (const Block& b : m.blocks) per_scene = capped_sum(per_scene, block_size(b));
    const uint64_t count = capped_product(per_scene, m.scenes.size());
    if (count > kMaxItems) throw InputError(too_many(a, manifest_count(m)));
    w.blocks.insert(w.blocks.end(), m.blocks.begin(), m.blocks.end());
    for (const fs::path& scene : m.scenes)
      for (size_t b = 0; b < m.blocks.size(); ++b) {
        const uint64_t n = block_size(m.blocks[b]);
        w.segments.push_back({scene, a, first_block + b, w.size, n});
        w.size = capped_sum(w.size, n);
      }
    manifests.emplace_back(a, std::move(m));
  }
  if (w.size > kMaxItems) {
    long double total = 0;
    for (const auto& [path, m] : manifests) total += manifest_count(m);
    throw InputError(
        too_many("the scenes and manifests together", total + (inputs.size() - manifests.size())));
  }
  if (!names_may_collide(w)) return w;
  w.lazy = false;
  size_t next_manifest = 0;
  for (const std::string& a : inputs) {
    std::vector<Item> items;
    if (fs::path(a).extension() == ".json")
      items = read_manifest(a, manifests[next_manifest++].second, d);
    else
      items = {make_item(a, "", json::object(), d)};
    w.items.insert(w.items.end(), std::make_move_iterator(items.begin()),
                   std::make_move_iterator(items.end()));
  }
  w.items = dedupe(std::move(w.items));
  w.size = w.items.size();
  w.segments.clear();
  return w;
}

// Item k of the list: its segment, then k's digits over the block's lists.
Item work_item(const WorkList& w, uint64_t k) {
  if (!w.lazy) return w.items[k];
  auto seg = std::upper_bound(w.segments.begin(), w.segments.end(), k,
                              [](uint64_t v, const Segment& s) { return v < s.first; });
  const Segment& s = *std::prev(seg);
  const Block& b = w.blocks[s.block];
  uint64_t rest = k - s.first;
  std::vector<size_t> digit(b.axes.size());
  for (size_t a = b.axes.size(); a-- > 0;) {
    digit[a] = size_t(rest % b.axes[a].values.size());
    rest /= b.axes[a].values.size();
  }
  json settings = json::object();
  for (size_t a = 0; a < b.axes.size(); ++a)
    for (const auto& [key, value] : b.axes[a].values[digit[a]]) settings[key] = value;
  return make_item(s.scene, s.manifest, std::move(settings), w.defaults);
}

// The image's record says it was made from these settings, these inputs and
// this code, and its images are there.
bool is_up_to_date(const Item& it, const fs::path& out) {
  if (!inputs_complete(it.inputs)) return false;
  for (const char* ext : {".exr", ".png"})
    if (!fs::is_regular_file(out / (it.name + ext))) return false;
  std::optional<std::string> text = read_text(out / (it.name + ".json"));
  if (!text) return false;
  json r = json::parse(*text, nullptr, false);
  if (r.is_discarded() || !r.is_object()) return false;
  return r.value("settings", json()) == it.settings && r.value("inputs", json()) == it.inputs &&
         r.value("commit", json()) == json(SHAFTS_GIT_COMMIT);
}

// --- Rendering one item -------------------------------------------------------------

FrameSpec make_frame(std::shared_ptr<const Scene> scene, const json& s) {
  FrameSpec f = spec_from_scene(std::move(scene));
  apply_settings(f, settings_from_batch(s));
  return f;
}

json vec3(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }

// Every value the frame was rendered with, whether set or the scene's: the
// registry's settings, and what no setting changes.
json frame_json(const FrameSpec& f) {
  const AtmosphereParams& a = f.atmosphere;
  json frame = {
      {"terrain_albedo", f.terrain_albedo},
      {"shafts", f.has_shafts()},
      {"atmosphere",
       {{"ground_radius", a.ground_radius},
        {"top_radius", a.top_radius},
        {"rayleigh_scattering", vec3(a.rayleigh_scattering)},
        {"rayleigh_scale_height", a.rayleigh_scale_height},
        {"mie_scattering", a.mie_scattering},
        {"mie_extinction", a.mie_extinction},
        {"mie_scale_height", a.mie_scale_height},
        {"mie_g", a.mie_g},
        {"sun_irradiance", vec3(a.sun_irradiance)},
        {"sun_angular_radius", a.sun_angular_radius}}},
  };
  add_settings_to_record(frame, f);
  return frame;
}

json device_json(const Device& d) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 p{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vkGetPhysicalDeviceProperties2(d.physical, &p);
  uint32_t v = p.properties.apiVersion;
  return {{"name", p.properties.deviceName},
          {"driver", driver.driverName},
          {"driver_info", driver.driverInfo},
          {"api", std::to_string(VK_API_VERSION_MAJOR(v)) + "." +
                      std::to_string(VK_API_VERSION_MINOR(v)) + "." +
                      std::to_string(VK_API_VERSION_PATCH(v))}};
}

std::string utc_now() {
  std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// --- Progress -----------------------------------------------------------------------

// On a terminal: one line redrawn with \r. Otherwise: one line per image. Every
// write holds the lock, so lines from parallel jobs never interleave.
class Progress {
 public:
  explicit Progress(size_t total) : total_(total), start_(Clock::now()) {
    tty_ = isatty(STDOUT_FILENO) == 1;
    const char* no_color = std::getenv("NO_COLOR");
    const char* term = std::getenv("TERM");
    color_ = tty_ && !(no_color && *no_color) && !(term && std::string(term) == "dumb");
  }
  bool tty() const { return tty_; }
  std::string red(const std::string& s) const { return color_ ? "\033[31m" + s + "\033[0m" : s; }

  void info(const std::string& line) {
    std::lock_guard l(m_);
    clear();
    std::cout << line << "\n" << std::flush;
    draw();
  }
  // One line on stderr, unless this exact line was already reported.
  void error(const std::string& line) {
    std::lock_guard l(m_);
    if (!reported_.insert(line).second) return;
    clear();
    std::cerr << "shafts batch: " << one_line(line) << "\n" << std::flush;
    draw();
  }
  void finished(const std::string& name, bool ok, const std::string& detail) {
    report(name, ok ? "rendered " : "failed   ", ok, detail);
  }
  // An image another batch process rendered meanwhile.
  void skipped(const std::string& name) {
    report(name, "up to date ", true, "rendered by another batch");
  }
  void end() {
    std::lock_guard l(m_);
    clear();
  }

 private:
  void report(const std::string& name, const char* state, bool ok, const std::string& detail) {
    std::lock_guard l(m_);
    ++done_;
    if (!ok) ++failed_;
    last_ = name;
    if (tty_) {
      draw();
    } else {
      std::cout << "[" << done_ << "/" << total_ << "] " << state << name
                << (detail.empty() ? "" : "  " + one_line(detail)) << "\n"
                << std::flush;
    }
  }
  void clear() {
    if (!tty_ || drawn_ == 0) return;
    std::cout << "\r" << std::string(drawn_, ' ') << "\r" << std::flush;
    drawn_ = 0;
  }
  void draw() {
    if (!tty_ || total_ == 0) return;
    winsize ws{};
    size_t cols = ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 ? ws.ws_col : 80;
    const size_t bar = 24, filled = bar * done_ / total_;
    std::ostringstream o;
    o << "[" << std::string(filled, '#') << std::string(bar - filled, '.') << "] " << done_ << "/"
      << total_;
    if (done_ > 0 && done_ < total_) {
      double eta = seconds_since(start_) / double(done_) * double(total_ - done_);
      o << "  eta " << int(eta) / 60 << ":" << std::setw(2) << std::setfill('0') << int(eta) % 60;
    }
    std::string text = o.str(), plain_tail;
    if (!last_.empty()) plain_tail = "  " + last_;
    size_t plain = text.size() + (failed_ ? std::to_string(failed_).size() + 9 : 0);
    if (plain + plain_tail.size() + 1 > cols)
      plain_tail = plain + 1 < cols ? plain_tail.substr(0, cols - plain - 1) : "";
    std::cout << "\r" << text;
    if (failed_) std::cout << "  " << red(std::to_string(failed_) + " failed");
    std::cout << plain_tail;
    size_t len = plain + plain_tail.size();
    if (len < drawn_) std::cout << std::string(drawn_ - len, ' ');
    std::cout << std::flush;
    drawn_ = std::max(len, drawn_);
  }

  std::mutex m_;
  size_t total_, done_ = 0, failed_ = 0, drawn_ = 0;
  Clock::time_point start_;
  bool tty_ = false, color_ = false;
  std::string last_;
  std::set<std::string> reported_;
};

// Scenes loaded once and shared by the jobs, dropped when no image still to
// render needs them.
class SceneCache {
 public:
  void expect(const std::string& key) {
    std::lock_guard l(m_);
    ++entries_[key].remaining;
  }
  std::shared_ptr<const Scene> get(const std::string& key) {
    std::shared_future<std::shared_ptr<const Scene>> f;
    std::promise<std::shared_ptr<const Scene>> p;
    bool load = false;
    {
      std::lock_guard l(m_);
      Entry& e = entries_[key];
      if (!e.future.valid()) {
        e.future = p.get_future().share();
        load = true;
      }
      f = e.future;
    }
    if (load) {
      try {
        p.set_value(std::make_shared<const Scene>(load_scene(key)));
      } catch (...) {
        p.set_exception(std::current_exception());
      }
    }
    return f.get();
  }
  void release(const std::string& key) {
    std::lock_guard l(m_);
    auto it = entries_.find(key);
    if (it != entries_.end() && --it->second.remaining == 0) entries_.erase(it);
  }

 private:
  struct Entry {
    std::shared_future<std::shared_ptr<const Scene>> future;
    size_t remaining = 0;
  };
  std::mutex m_;
  std::map<std::string, Entry> entries_;
};

struct Batch {
  std::vector<Item*> todo;
  fs::path out;
  DeviceOptions device;
  bool force = false;
  std::atomic<size_t> next{0};
  std::atomic<size_t> rendered{0}, failed{0};
  std::atomic<size_t> rendered_elsewhere{0};  // up to date by the time its turn came
  std::atomic<bool> stop{false};
  std::vector<std::string> failed_names;  // under failed_mutex
  std::mutex failed_mutex;
  SceneCache scenes;
  Progress* progress = nullptr;
};

std::string file_hash(const fs::path& p) {
  std::optional<std::string> h = sha256_file(p);
  if (!h) throw std::runtime_error(p.string() + ": cannot be read back");
  return *h;
}

void write_text(const fs::path& p, const std::string& text) {
  write_file_atomically(
      p, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
      "batch");
}

// OUTDIR/NAME.lock, flock(2)ed while this process renders the image, so that
// two batch processes on one folder (overlapping shards, a batch run again
// while the first still runs) never write one image at once. The kernel lets
// go of a dead process's lock; the holder removes the file before letting go.
class ItemLock {
 public:
  // Blocks until held; `waited` says whether another process held it first.
  ItemLock(const fs::path& path, bool& waited) : path_(path) {
    waited = false;
    for (;;) {
      fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd_ < 0) fail("cannot create");
      if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK) fail("cannot lock");
        waited = true;
        while (::flock(fd_, LOCK_EX) != 0)
          if (errno != EINTR) fail("cannot lock");
      }
      // A lock on a file its holder has since removed guards nothing: take
      // the one now at the path.
      struct stat held {
      }, now{};
      if (::fstat(fd_, &held) == 0 && ::stat(path.c_str(), &now) == 0 &&
          held.st_dev == now.st_dev && held.st_ino == now.st_ino)
        return;
      ::close(fd_);
    }
  }
  ~ItemLock() {
    ::unlink(path_.c_str());
    ::close(fd_);
  }
  ItemLock(const ItemLock&) = delete;
  ItemLock& operator=(const ItemLock&) = delete;

 private:
  [[noreturn]] void fail(const char* what) {
    const int err = errno;
    if (fd_ >= 0) ::close(fd_);
    throw std::runtime_error(path_.string() + ": " + what +
                             " the lock file: " + std::strerror(err));
  }
  fs::path path_;
  int fd_ = -1;
};

// Renders one image and writes NAME.exr, NAME.png, then NAME.json, the record
// with the SHA-256 of both images as written.
void render_item(Batch& b, const Item& it, Renderer& r, std::shared_ptr<const Scene> scene,
                 double load_ms, bool& device_failed) {
  FrameSpec spec = make_frame(std::move(scene), it.settings);
  RenderResult res;
  device_failed = true;
  res = r.render(spec);
  device_failed = false;
  auto t0 = Clock::now();
  const fs::path base = b.out / it.name;
  std::error_code ec;
  fs::remove(base.string() + ".json", ec);  // from here on the image is not up to date
  write_exr(base.string() + ".exr", res.hdr);
  write_png_rgba8(base.string() + ".png", res.ldr.width, res.ldr.height, res.ldr.rgba);
  double gpu = 0;
  json passes = json::array();
  for (const PassTime& p : res.pass_ms) {
    passes.push_back({{"pass", p.pass}, {"ms", p.ms}});
    gpu += p.ms;
  }
  json rec = {
      {"name", it.name},
      {"scene", it.scene.string()},
      {"manifest", it.manifest.empty() ? json(nullptr) : json(it.manifest)},
      {"settings", it.settings},
      {"frame", frame_json(spec)},
      {"inputs", it.inputs},
      {"commit", SHAFTS_GIT_COMMIT},
      {"version", SHAFTS_VERSION},
      {"device", device_json(r.device())},
      {"validation", b.device.validate || (std::getenv("SHAFTS_VALIDATE") &&
                                           std::string(std::getenv("SHAFTS_VALIDATE")) == "1")},
      {"time", utc_now()},
      {"pass_ms", passes},
      {"gpu_ms", gpu},
      {"wall_ms", res.wall_ms},
      {"load_ms", load_ms},
      {"write_ms", seconds_since(t0) * 1e3},
      {"files", {{"exr", it.name + ".exr"}, {"png", it.name + ".png"}}},
      {"files_sha256",
       {{"exr", file_hash(base.string() + ".exr")}, {"png", file_hash(base.string() + ".png")}}},
  };
  write_text(base.string() + ".json", rec.dump(2) + "\n");
}

// Renders `it` under its lock on this job's renderer, made on first use.
// Returns false, rendering nothing, when the image is up to date by then:
// another batch process on the folder rendered it meanwhile (with --force:
// while this one waited for it).
bool render_locked(Batch& b, const Item& it, std::unique_ptr<Renderer>& r,
                   std::shared_ptr<const Scene>& last_scene, Clock::time_point t0) {
  bool waited = false;
  ItemLock lock(b.out / (it.name + ".lock"), waited);
  if ((waited || !b.force) && is_up_to_date(it, b.out)) return false;
  std::shared_ptr<const Scene> scene = b.scenes.get(it.scene.string());
  double load_ms = seconds_since(t0) * 1e3;
  if (!r) {
    try {
      r = std::make_unique<Renderer>(b.device);
    } catch (const std::exception& e) {
      b.progress->error(std::string("device: ") + e.what() + " (stopping)");
      b.stop = true;
      throw;
    }
  }
  bool device_failed = false;
  try {
    render_item(b, it, *r, scene, load_ms, device_failed);
    last_scene = scene;
  } catch (...) {
    if (device_failed) {  // start the next image on a fresh device
      r.reset();
      last_scene.reset();
    }
    throw;
  }
  return true;
}

void worker(Batch& b) {
  std::unique_ptr<Renderer> r;
  // The scene this renderer last drew, kept alive: the renderer knows its
  // uploaded terrain by the Scene's address, which a freed scene could pass on.
  std::shared_ptr<const Scene> last_scene;
  for (;;) {
    if (b.stop) return;
    size_t i = b.next++;
    if (i >= b.todo.size()) return;
    const Item& it = *b.todo[i];
    auto t0 = Clock::now();
    bool ok = false, elsewhere = false;
    std::string detail;
    try {
      elsewhere = !render_locked(b, it, r, last_scene, t0);
      ok = true;
      std::ostringstream o;
      o << std::fixed << std::setprecision(2) << seconds_since(t0) << " s";
      detail = o.str();
    } catch (const SceneError& e) {
      b.progress->error(e.what());
      detail = e.what();
    } catch (const std::exception& e) {
      std::string msg = e.what();
      while (!msg.empty() && msg.back() == '\n') msg.pop_back();
      if (!b.stop) b.progress->error(it.name + ": " + msg);
      detail = msg;
    }
    const std::string key = it.scene.string();
    b.scenes.release(key);
    if (elsewhere) {  // its outcome is the other batch's to record
      ++b.rendered_elsewhere;
      b.progress->skipped(it.name);
      continue;
    }
    const std::string not_recorded =
        record_outcome(b.out, {it.name, key, it.manifest, it.settings, ok ? "" : detail});
    if (!not_recorded.empty()) b.progress->error(not_recorded);
    if (ok) {
      ++b.rendered;
    } else {
      ++b.failed;
      std::lock_guard l(b.failed_mutex);
      b.failed_names.push_back(it.name);
    }
    b.progress->finished(it.name, ok, detail);
  }
}

std::pair<size_t, size_t> parse_shard(const std::string& v) {
  auto bad = [&] {
    return cli::UsageError("--shard: expected I/N with 0 <= I < N, got '" + v + "'");
  };
  size_t slash = v.find('/');
  if (slash == std::string::npos) throw bad();
  size_t i = 0, n = 0;
  auto [pi, ei] = std::from_chars(v.data(), v.data() + slash, i);
  auto [pn, en] = std::from_chars(v.data() + slash + 1, v.data() + v.size(), n);
  if (ei != std::errc() || pi != v.data() + slash || en != std::errc() ||
      pn != v.data() + v.size() || n == 0 || i >= n || n > 1000000)
    throw bad();
  return {i, n};
}

}  // namespace

int run_batch(const std::vector<std::string>& args) {
  cli::Command c{"batch",
                 "Render scenes and manifest variants into OUTDIR: NAME.exr, NAME.png, NAME.json "
                 "per image; skips images already up to date.",
                 "SCENE|MANIFEST.json...",
                 SIZE_MAX,
                 {},
                 {}};
  std::string out;
  int jobs = 1;
  bool force = false, list = false, summary = false;
  std::pair<size_t, size_t> shard{0, 1};
  Defaults defaults;
  DeviceOptions dopt;
  c.options.push_back({"--output", "-o", "OUTDIR", "directory for the images and records", "",
                       [&](const std::string& v) { out = v; }});
  c.options.push_back({"--jobs", "-j", "N", "images rendered at once, each job with its own device",
                       "1",
                       [&](const std::string& v) { jobs = cli::parse_int("--jobs", v, 1, 64); }});
  c.options.push_back({"--force", "", "", "render every image, even those up to date", "",
                       [&](const std::string&) { force = true; }});
  c.options.push_back({"--shard", "", "I/N",
                       "render only items k with k mod N == I of the work list (job arrays)", "0/1",
                       [&](const std::string& v) { shard = parse_shard(v); }});
  c.options.push_back({"--list", "", "",
                       "print this shard's images (name, state, scene) and exit; renders nothing",
                       "", [&](const std::string&) { list = true; }});
  c.options.push_back({"--summary", "", "",
                       "then write OUTDIR's summary.csv, summary.json and contact_sheet.png from "
                       "its records (without SCENES: only that)",
                       "", [&](const std::string&) { summary = true; }});
  c.options.push_back({"--width", "", "W", "width of images whose manifest sets none",
                       "the scene's", [&](const std::string& v) {
                         defaults.width = uint32_t(cli::parse_int("--width", v, 1, 16384));
                       }});
  c.options.push_back({"--height", "", "H", "height of images whose manifest sets none",
                       "the scene's", [&](const std::string& v) {
                         defaults.height = uint32_t(cli::parse_int("--height", v, 1, 16384));
                       }});
  add_device_options(c, dopt);
  c.see_also = "engine/app/README.md";
  if (!cli::parse(c, args)) return 0;
  if (c.positional.empty() && (!summary || list))
    throw cli::UsageError("no scenes given (see shafts batch --help)");
  if (out.empty() && !list) throw cli::UsageError("-o OUTDIR is required");
  if (c.positional.empty()) {
    write_batch_summary(out);
    return 0;
  }

  // The same arguments give the same work list on every machine, which is
  // what --shard relies on.
  WorkList work;
  try {
    work = work_list(c.positional, defaults);
  } catch (const InputError& e) {
    std::cerr << "shafts batch: " << e.what() << "\n";
    return 1;
  }
  std::map<std::string, json> inputs;  // per scene file
  auto prepare = [&](Item& it) {
    auto [pos, fresh] = inputs.emplace(it.scene.string(), json());
    if (fresh) pos->second = scene_inputs(it.scene);
    it.inputs = pos->second;
    it.up_to_date = !force && !out.empty() && is_up_to_date(it, out);
  };
  if (list) {  // streamed: a shard of any list prints at once, in little memory
    for (uint64_t k = shard.first; k < work.size; k += shard.second) {
      Item it = work_item(work, k);
      prepare(it);
      std::cout << it.name << "\t" << (it.up_to_date ? "up to date" : "to render") << "\t"
                << it.scene.string() << "\n";
    }
    return 0;
  }
  std::vector<Item> mine;
  size_t current = 0;
  for (uint64_t k = shard.first; k < work.size; k += shard.second) {
    mine.push_back(work_item(work, k));
    prepare(mine.back());
    current += mine.back().up_to_date;
  }

  fs::create_directories(out);
  Batch b;
  b.out = out;
  b.device = dopt;
  b.force = force;
  for (Item& it : mine)
    if (!it.up_to_date) {
      b.todo.push_back(&it);
      b.scenes.expect(it.scene.string());
    }
  Progress progress(b.todo.size());
  b.progress = &progress;
  std::ostringstream head;
  head << "shafts batch: " << mine.size() << " image" << (mine.size() == 1 ? "" : "s");
  if (shard.second > 1)
    head << " (shard " << shard.first << "/" << shard.second << " of " << work.size << ")";
  head << ": " << b.todo.size() << " to render, " << current << " up to date";
  size_t threads = std::min<size_t>(size_t(jobs), b.todo.size());
  if (threads > 1) head << ", " << threads << " jobs";
  progress.info(head.str());
  if (!progress.tty())
    for (const Item& it : mine)
      if (it.up_to_date) progress.info("up to date " + it.name);

  auto start = Clock::now();
  std::vector<std::thread> pool;
  for (size_t t = 0; t + 1 < threads; ++t) pool.emplace_back(worker, std::ref(b));
  if (threads > 0) worker(b);
  for (std::thread& t : pool) t.join();
  progress.end();

  current += b.rendered_elsewhere;
  size_t failed =
      b.failed + (b.todo.size() -
                  std::min(b.todo.size(), size_t(b.rendered + b.failed + b.rendered_elsewhere)));
  std::ostringstream sum;
  sum << "shafts batch: " << b.rendered << " rendered, " << current << " up to date, ";
  std::string f = std::to_string(failed) + " failed";
  sum << (failed ? progress.red(f) : f) << " in " << std::fixed << std::setprecision(1)
      << seconds_since(start) << " s";
  std::cout << sum.str() << "\n" << std::flush;
  if (summary) write_batch_summary(out);
  if (failed) {
    std::sort(b.failed_names.begin(), b.failed_names.end());
    std::string names;
    for (const std::string& n : b.failed_names) names += (names.empty() ? "" : ", ") + n;
    if (failed > b.failed_names.size())
      names += (names.empty() ? "" : ", ") + std::to_string(failed - b.failed_names.size()) +
               " not attempted";
    std::cerr << "shafts batch: " << failed << " failed: " << names << "\n";
    return 1;
  }
  return 0;
}

BatchList batch_list(const std::vector<std::string>& inputs, std::optional<uint32_t> width,
                     std::optional<uint32_t> height, uint64_t shard, uint64_t shards) {
  WorkList w = work_list(inputs, Defaults{width, height});
  BatchList out{w.size, w.lazy, {}};
  for (uint64_t k = shard; k < w.size; k += shards) {
    Item it = work_item(w, k);
    out.items.push_back({it.name, it.scene.string(), it.settings.dump()});
  }
  return out;
}

std::vector<BatchKeyText> batch_key_texts() {
  std::vector<BatchKeyText> out;
  for (const Key& k : keys()) {
    std::string option;
    for (const Setting& s : frame_settings())
      if (std::string(s.batch.key) == k.name) option = s.option;
    if (k.type == KeyType::Size)
      option = std::string(find_setting("width")->option) + " " + find_setting("height")->option;
    out.push_back({k.name, expected_text(k), option, k.token});
  }
  return out;
}

}  // namespace shafts
