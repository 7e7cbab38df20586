#include "bench/bench.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "engine/cli.h"
#include "engine/renderer.h"
#include "git_commit.h"

namespace shafts {
namespace {

struct Stats {
  double median = 0, min = 0, max = 0;
  size_t n = 0;
};

Stats stats_of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}

std::string fmt(const Stats& s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(2) << s.median << " (" << s.min << "–" << s.max << ")";
  return o.str();
}

// One configuration: a frame to render repeatedly.
struct Config {
  std::string name;   // e.g. "sky cold"
  std::string scene;  // path, or "" for the embedded sky
  bool cold = false;  // recompute the persistent tables every frame
};

struct Measured {
  Config config;
  std::map<std::string, std::vector<double>> pass_ms;  // per pass, one value per frame
  std::vector<double> gpu_ms, wall_ms;
  double peak_device_mib = 0;
};

std::string device_description(const Device& d) {
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 p{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &driver};
  vkGetPhysicalDeviceProperties2(d.physical, &p);
  return std::string(p.properties.deviceName) + ", " + driver.driverName + " " + driver.driverInfo;
}

}  // namespace

int run_bench(const std::vector<std::string>& args) {
  cli::Command c{"bench",      "Time frames: per-pass GPU times and wall-clock frame times.",
                 "[SCENE...]", 16,
                 {},           {}};
  bool quick = false;
  std::string out_dir;
  uint32_t width = 640, height = 480;
  int frames = 20, warmup = 3;
  std::string device;
  c.options.push_back({"--quick", "", "", "one small configuration set, few frames (for CI)", "",
                       [&](const std::string&) { quick = true; }});
  c.options.push_back({"--out", "", "DIR", "write results.csv, results.json and results.md there",
                       "print the table only", [&](const std::string& v) { out_dir = v; }});
  c.options.push_back({"--width", "", "W", "frame width", "640", [&](const std::string& v) {
                         width = uint32_t(cli::parse_int("--width", v, 1, 16384));
                       }});
  c.options.push_back({"--height", "", "H", "frame height", "480", [&](const std::string& v) {
                         height = uint32_t(cli::parse_int("--height", v, 1, 16384));
                       }});
  c.options.push_back(
      {"--frames", "", "N", "counted frames per configuration", "20",
       [&](const std::string& v) { frames = cli::parse_int("--frames", v, 1, 100000); }});
  c.options.push_back({"--device", "", "N|NAME", "Vulkan device", "a GPU if there is one",
                       [&](const std::string& v) { device = v; }});
  if (!cli::parse(c, args)) return 0;
  if (quick) {
    frames = std::min(frames, 3);
    warmup = 1;
    width = std::min(width, 160u);
    height = std::min(height, 120u);
  }

  std::vector<Config> configs = {{"sky (steady: dome reused)", "", false},
                                 {"sky (cold: g_sun and dome recomputed)", "", true}};
  std::vector<std::string> scenes = c.positional;
  if (scenes.empty() && !quick) scenes = {"scenes/valley.gltf"};
  for (const std::string& s : scenes)
    configs.push_back({std::filesystem::path(s).stem().string(), s, false});

  DeviceOptions dopt;
  dopt.selector = device;
  Renderer r(dopt);
  std::vector<Measured> results;
  for (const Config& cfg : configs) {
    FrameSpec spec;
    if (!cfg.scene.empty()) {
      spec = spec_from_scene(std::make_shared<const Scene>(load_scene(cfg.scene)));
    } else {
      spec.camera.position = {0, 1.7, 0};
      spec.camera.yfov = 60.0 * std::numbers::pi / 180;
      spec.sun_direction = sun_direction(30.0 * std::numbers::pi / 180, 0.0);
    }
    spec.width = width;
    spec.height = height;
    Measured m{cfg, {}, {}, {}, 0};
    r.invalidate_persistent();
    for (int i = 0; i < warmup + frames; ++i) {
      if (cfg.cold) r.invalidate_persistent();
      RenderResult res = r.render(spec);
      if (i < warmup) continue;
      double total = 0;
      for (const PassTime& p : res.pass_ms) {
        m.pass_ms[p.pass].push_back(p.ms);
        total += p.ms;
      }
      m.gpu_ms.push_back(total);
      m.wall_ms.push_back(res.wall_ms);
    }
    m.peak_device_mib = double(device_memory_stats(r.device()).peak) / (1024.0 * 1024.0);
    results.push_back(std::move(m));
  }

  // Report.
  std::ostringstream md;
  md << "# shafts bench\n\n"
     << "- device: " << device_description(r.device()) << "\n"
     << "- resolution: " << width << "x" << height << "\n"
     << "- frames: " << frames << " counted after " << warmup << " warm-up\n"
     << "- commit: " << SHAFTS_GIT_COMMIT << "\n\n"
     << "Times in ms: median (min–max). GPU = sum of the passes' timestamp intervals; wall = "
        "record + submit + wait on the host.\n\n"
     << "On lavapipe a compute pass's timestamps under-report it: its work runs later, and its "
        "time shows up in the next graphics pass's interval or in none (measured: an 8x heavier "
        "gsun pass still read 0.01 ms; an execution barrier before the end timestamp moved the "
        "time into the following pass instead). Compare compute-heavy configurations by wall "
        "time.\n\n"
     << "| configuration | pass | GPU ms |\n|---|---|---|\n";
  nlohmann::json js;
  js["device"] = device_description(r.device());
  js["width"] = width;
  js["height"] = height;
  js["frames"] = frames;
  js["commit"] = SHAFTS_GIT_COMMIT;
  std::ostringstream csv;
  csv << "configuration,pass,median_ms,min_ms,max_ms,frames\n";
  for (const Measured& m : results) {
    nlohmann::json jc;
    jc["name"] = m.config.name;
    jc["scene"] = m.config.scene;
    for (const auto& [pass, v] : m.pass_ms) {
      Stats s = stats_of(v);
      md << "| " << m.config.name << " | " << pass << " | " << fmt(s) << " |\n";
      csv << '"' << m.config.name << "\"," << pass << ',' << s.median << ',' << s.min << ','
          << s.max << ',' << s.n << "\n";
      jc["passes"][pass] = {{"median_ms", s.median}, {"min_ms", s.min}, {"max_ms", s.max}};
    }
    Stats g = stats_of(m.gpu_ms), w = stats_of(m.wall_ms);
    md << "| " << m.config.name << " | **all passes (GPU)** | " << fmt(g) << " |\n";
    md << "| " << m.config.name << " | **frame (wall)** | " << fmt(w) << " |\n";
    csv << '"' << m.config.name << "\",gpu_total," << g.median << ',' << g.min << ',' << g.max
        << ',' << g.n << "\n";
    csv << '"' << m.config.name << "\",wall," << w.median << ',' << w.min << ',' << w.max << ','
        << w.n << "\n";
    jc["gpu_ms"] = {{"median", g.median}, {"min", g.min}, {"max", g.max}};
    jc["wall_ms"] = {{"median", w.median}, {"min", w.min}, {"max", w.max}};
    jc["peak_device_mib"] = m.peak_device_mib;
    js["configurations"].push_back(jc);
  }
  std::cout << md.str();
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    std::vector<uint8_t> bytes;
    auto put = [&](const std::string& name, const std::string& text) {
      write_file_atomically(
          std::filesystem::path(out_dir) / name,
          std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
          "bench");
    };
    put("results.md", md.str());
    put("results.csv", csv.str());
    put("results.json", js.dump(2) + "\n");
  }
  return 0;
}

}  // namespace shafts
