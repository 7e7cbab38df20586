#include "engine/app/batch.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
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

// One variants object -> its cartesian product, in key-table order.
std::vector<json> expand_variants(const json& variants, const std::string& where) {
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
  std::vector<json> product = {json::object()};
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
    std::vector<json> next;
    for (const json& p : product)
      for (const json::object_t& add : values) {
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

std::string image_name(const fs::path& scene, const json& s) {
  std::string name = stem_of(scene);
  for (const Key& k : keys()) {
    if (!s.contains(k.name) || k.type == KeyType::Size || std::string(k.name) == "width" ||
        std::string(k.name) == "height")
      continue;
    const json& v = s[k.name];
    std::string value = v.is_string() ? v.get<std::string>() : number_text(v.get<double>());
    if (k.type == KeyType::ImageFormats)  // file names without '=' and ','
      for (char& c : value) c = c == '=' ? '-' : c == ',' ? '+' : c;
    name += "_" + std::string(k.token) + value;
  }
  if (s.contains("width") && s.contains("height"))
    name += "_" + std::to_string(s["width"].get<int64_t>()) + "x" +
            std::to_string(s["height"].get<int64_t>());
  else if (s.contains("width"))
    name += "_w" + std::to_string(s["width"].get<int64_t>());
  else if (s.contains("height"))
    name += "_h" + std::to_string(s["height"].get<int64_t>());
  return name;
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

// A manifest: {"scenes": [...], "variants": {...} or [{...}, ...]}; scene paths
// relative to the manifest. Every problem is an InputError naming the file and
// the key.
std::vector<Item> read_manifest(const std::string& path, const Defaults& d) {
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
  std::vector<json> combos;
  if (!m.contains("variants")) {
    combos = {json::object()};
  } else if (m["variants"].is_array()) {
    if (m["variants"].empty()) throw InputError(path + ": variants: is empty");
    for (size_t i = 0; i < m["variants"].size(); ++i) {
      std::vector<json> c =
          expand_variants(m["variants"][i], path + ": variants[" + std::to_string(i) + "]");
      combos.insert(combos.end(), c.begin(), c.end());
    }
  } else {
    combos = expand_variants(m["variants"], path + ": variants");
  }
  std::vector<Item> items;
  const fs::path dir = fs::path(path).parent_path();
  for (size_t i = 0; i < m["scenes"].size(); ++i) {
    const json& s = m["scenes"][i];
    if (!s.is_string() || s.get<std::string>().empty())
      throw InputError(path + ": scenes[" + std::to_string(i) + "]: expected a file name, got " +
                       s.dump());
    fs::path p(s.get<std::string>());
    if (p.is_relative()) p = dir / p;
    for (const json& c : combos) items.push_back(make_item(p, path, c, d));
  }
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
    std::lock_guard l(m_);
    ++done_;
    if (!ok) ++failed_;
    last_ = name;
    if (tty_) {
      draw();
    } else {
      std::cout << "[" << done_ << "/" << total_ << "] " << (ok ? "rendered " : "failed   ") << name
                << (detail.empty() ? "" : "  " + one_line(detail)) << "\n"
                << std::flush;
    }
  }
  void end() {
    std::lock_guard l(m_);
    clear();
  }

 private:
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
  std::atomic<size_t> next{0};
  std::atomic<size_t> rendered{0}, failed{0};
  std::atomic<bool> stop{false};
  std::vector<std::string> failed_names;  // under failed_mutex
  std::mutex failed_mutex;
  SceneCache scenes;
  Progress* progress = nullptr;
};

void write_text(const fs::path& p, const std::string& text) {
  write_file_atomically(
      p, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
      "batch");
}

// Renders one image and writes NAME.exr, NAME.png, then NAME.json.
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
  };
  write_text(base.string() + ".json", rec.dump(2) + "\n");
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
    const std::string key = it.scene.string();
    auto t0 = Clock::now();
    bool ok = false;
    std::string detail;
    try {
      std::shared_ptr<const Scene> scene = b.scenes.get(key);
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
    b.scenes.release(key);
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

  // The work list: every argument's images in argument order, each manifest's
  // scenes x variants in its order. The same arguments give the same list on
  // every machine, which is what --shard relies on.
  std::vector<Item> all;
  try {
    for (const std::string& a : c.positional) {
      std::vector<Item> items;
      if (fs::path(a).extension() == ".json")
        items = read_manifest(a, defaults);
      else
        items = {make_item(a, "", json::object(), defaults)};
      all.insert(all.end(), std::make_move_iterator(items.begin()),
                 std::make_move_iterator(items.end()));
    }
    all = dedupe(std::move(all));
  } catch (const InputError& e) {
    std::cerr << "shafts batch: " << e.what() << "\n";
    return 1;
  }
  std::vector<Item> mine;
  for (size_t k = 0; k < all.size(); ++k)
    if (k % shard.second == shard.first) mine.push_back(std::move(all[k]));

  std::map<std::string, json> inputs;  // per scene file
  size_t current = 0;
  for (Item& it : mine) {
    auto [pos, fresh] = inputs.emplace(it.scene.string(), json());
    if (fresh) pos->second = scene_inputs(it.scene);
    it.inputs = pos->second;
    it.up_to_date = !force && !out.empty() && is_up_to_date(it, out);
    current += it.up_to_date;
  }
  if (list) {
    for (const Item& it : mine)
      std::cout << it.name << "\t" << (it.up_to_date ? "up to date" : "to render") << "\t"
                << it.scene.string() << "\n";
    return 0;
  }

  fs::create_directories(out);
  Batch b;
  b.out = out;
  b.device = dopt;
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
    head << " (shard " << shard.first << "/" << shard.second << " of " << all.size() << ")";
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

  size_t failed =
      b.failed + (b.todo.size() - std::min(b.todo.size(), size_t(b.rendered + b.failed)));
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
