#include "engine/app/cli.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <sstream>

#include "engine/graph/access.h"

namespace shafts::cli {

std::string help_text(const Command& cmd) {
  std::ostringstream o;
  o << "usage: shafts " << cmd.name;
  if (!cmd.positional_name.empty()) o << " " << cmd.positional_name;
  o << " [options]\n" << cmd.summary << "\n\noptions:\n";
  for (const Option& opt : cmd.options) {
    std::string left = "  ";
    if (!opt.short_name.empty()) left += opt.short_name + ", ";
    left += opt.name;
    if (!opt.value_name.empty()) left += " " + opt.value_name;
    o << left;
    o << std::string(left.size() < 30 ? 30 - left.size() : 1, ' ') << opt.help;
    if (!opt.default_text.empty()) o << " (default: " << opt.default_text << ")";
    o << "\n";
  }
  o << "  -h, --help                  print this help and exit\n";
  o << "  --version                   print the version and exit\n";
  if (!cmd.see_also.empty()) o << "\nSee " << cmd.see_also << ".\n";
  return o.str();
}

bool parse(Command& cmd, const std::vector<std::string>& args) {
  // --help and --version win wherever they are, even after a bad argument
  // (`shafts render --widht 3 --help` prints the help); an option's value
  // that happens to read "--help" is a value.
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      std::cout << help_text(cmd);
      return false;
    }
    if (a == "--version") {
      std::cout << "shafts " << SHAFTS_VERSION << "\n";
      return false;
    }
    for (const Option& o : cmd.options)
      if (!o.value_name.empty() && (o.name == a || (!o.short_name.empty() && o.short_name == a)))
        ++i;
  }
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(a[1]) || a[1] == '.'))) {
      std::string name = a, value;
      bool inline_value = false;
      if (auto eq = a.find('='); eq != std::string::npos && a.rfind("--", 0) == 0) {
        name = a.substr(0, eq);
        value = a.substr(eq + 1);
        inline_value = true;
      }
      const Option* opt = nullptr;
      for (const Option& o : cmd.options)
        if (o.name == name || (!o.short_name.empty() && o.short_name == name)) opt = &o;
      if (!opt)
        throw UsageError("unknown option '" + name + "' (see shafts " + cmd.name + " --help)");
      if (opt->value_name.empty()) {
        if (inline_value) throw UsageError(opt->name + ": takes no value");
        opt->parse("");
        continue;
      }
      if (!inline_value) {
        if (i + 1 >= args.size())
          throw UsageError(opt->name + ": needs a value " + opt->value_name);
        value = args[++i];
      }
      opt->parse(value);
      continue;
    }
    if (cmd.positional.size() >= cmd.max_positional)
      throw UsageError("unexpected argument '" + a + "' (see shafts " + cmd.name + " --help)");
    cmd.positional.push_back(a);
  }
  return true;
}

int parse_int(const std::string& option, const std::string& v, int min, int max) {
  int x = 0;
  auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || ptr != v.data() + v.size() || x < min || x > max)
    throw UsageError(option + ": expected an integer in [" + std::to_string(min) + ", " +
                     std::to_string(max) + "], got '" + v + "'");
  return x;
}

double parse_double(const std::string& option, const std::string& v, double min, double max) {
  double x = 0;
  auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || ptr != v.data() + v.size() || !std::isfinite(x) || x < min || x > max) {
    std::ostringstream o;
    o << option << ": expected a number in [" << min << ", " << max << "], got '" << v << "'";
    throw UsageError(o.str());
  }
  return x;
}

std::string parse_choice(const std::string& option, const std::string& v,
                         const std::vector<std::string>& choices) {
  for (const auto& c : choices)
    if (c == v) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : "|") + c;
  throw UsageError(option + ": expected one of " + list + ", got '" + v + "'");
}

std::pair<std::string, std::string> parse_image_format(const std::string& option,
                                                       const std::string& v) {
  size_t eq = v.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
    throw UsageError(option +
                     ": expected NAME=FORMAT (e.g. shafts_shielded=R32G32B32A32_SFLOAT), " +
                     "got '" + v + "'");
  std::string name = v.substr(0, eq), format = v.substr(eq + 1);
  if (!parse_format(format))
    throw UsageError(option + ": '" + format + "' is not a Vulkan format name (e.g. " +
                     "R16G16B16A16_SFLOAT)");
  return {name, format};
}

bool parse_on_off(const std::string& option, const std::string& v) {
  return parse_choice(option, v, {"on", "off"}) == "on";
}

std::vector<std::string> split_list(const std::string& option, const std::string& v) {
  std::vector<std::string> out;
  for (size_t start = 0;;) {
    size_t end = std::min(v.find(',', start), v.size());
    if (end == start) throw UsageError(option + ": an empty item in '" + v + "'");
    out.push_back(v.substr(start, end - start));
    if (end == v.size()) return out;
    start = end + 1;
  }
}

void throw_repeated_item(const std::string& option, const std::string& item) {
  throw UsageError(option + ": '" + item + "' is given twice");
}

std::vector<std::string> parse_choice_list(const std::string& option, const std::string& v,
                                           const std::vector<std::string>& choices) {
  return parse_list(option, v,
                    [&](const std::string& item) { return parse_choice(option, item, choices); });
}

std::vector<bool> parse_on_off_list(const std::string& option, const std::string& v) {
  return parse_list(option, v, [&](const std::string& item) { return parse_on_off(option, item); });
}

}  // namespace shafts::cli
