#include "engine/app/viewer_script.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace shafts {
namespace {

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\n"), b = s.find_last_not_of(" \t\n");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

double number(const std::string& step, const std::string& text) {
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    throw std::invalid_argument("--script: step '" + step + "': '" + text + "' is not a number");
  return v;
}

std::pair<double, double> two_numbers(const std::string& step, const std::string& text) {
  size_t comma = text.find(',');
  if (comma == std::string::npos)
    throw std::invalid_argument("--script: step '" + step + "': expected two numbers A,B");
  return {number(step, trim(text.substr(0, comma))), number(step, trim(text.substr(comma + 1)))};
}

}  // namespace

std::vector<ScriptFrame> parse_view_script(const std::string& script) {
  static const std::vector<std::string> kHoldable = {"w", "a", "s", "d", "q", "e", "shift", "ctrl"};
  std::vector<ScriptFrame> frames;
  ScriptFrame pending;  // sun: and key: wait here for the next frame
  bool has_pending = false;
  auto emit = [&](ScriptFrame f) {
    if (has_pending) {
      f.set_sun = pending.set_sun;
      f.sun_altitude_deg = pending.sun_altitude_deg;
      f.sun_azimuth_deg = pending.sun_azimuth_deg;
      f.pressed = pending.pressed;
      pending = ScriptFrame{};
      has_pending = false;
    }
    frames.push_back(std::move(f));
  };
  std::stringstream in(script);
  std::string step;
  while (std::getline(in, step, ';')) {
    step = trim(step);
    if (step.empty()) continue;
    size_t colon = step.find(':');
    if (colon == std::string::npos)
      throw std::invalid_argument("--script: step '" + step + "' has no ':'");
    std::string what = trim(step.substr(0, colon)), arg = trim(step.substr(colon + 1));
    if (what == "mouse") {
      ScriptFrame f;
      std::tie(f.mouse_dx, f.mouse_dy) = two_numbers(step, arg);
      emit(f);
    } else if (what == "sun") {
      std::tie(pending.sun_altitude_deg, pending.sun_azimuth_deg) = two_numbers(step, arg);
      pending.set_sun = has_pending = true;
    } else if (what == "key") {
      if (arg.empty()) throw std::invalid_argument("--script: step '" + step + "': no key");
      pending.pressed.push_back(arg);
      has_pending = true;
    } else {
      double n = number(step, arg);
      if (n < 0 || n > 100000 || n != std::floor(n))
        throw std::invalid_argument("--script: step '" + step + "': bad frame count");
      ScriptFrame f;
      if (what != "wait") {
        std::stringstream keys(what);
        std::string k;
        while (std::getline(keys, k, '+')) {
          k = trim(k);
          if (std::find(kHoldable.begin(), kHoldable.end(), k) == kHoldable.end())
            throw std::invalid_argument("--script: step '" + step + "': unknown key '" + k +
                                        "' (w a s d q e shift ctrl, or wait, mouse, sun, key)");
          f.held.push_back(k);
        }
      }
      for (int i = 0; i < int(n); ++i) emit(f);
    }
  }
  if (has_pending) emit(ScriptFrame{});
  return frames;
}

void add_script_input(const ScriptFrame& f, FlyInput& in) {
  for (const std::string& k : f.held) {
    in.forward |= k == "w";
    in.back |= k == "s";
    in.left |= k == "a";
    in.right |= k == "d";
    in.down |= k == "q";
    in.up |= k == "e";
    in.fast |= k == "shift";
    in.slow |= k == "ctrl";
  }
  in.look_dx += f.mouse_dx;
  in.look_dy += f.mouse_dy;
}

}  // namespace shafts
