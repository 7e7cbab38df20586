// Kept instead of CLI11 (Debian's libcli11-dev 2.1.2: ~9,400 header lines against cli.cpp's
// 113). CLI11 reports errors on two lines ("--width: Value abc not in range 1 to 16384",
// then "Run with --help for more information.") with exit codes 105-114, and lays out help
// as "Usage: shafts render [OPTIONS]" with "=640" where the tests pin one line, exit code 2,
// "usage: shafts render" and "(default: 640 or the scene's)"; it also takes "--validate=1"
// silently. Matching them needs a custom formatter and error handler: more code, not less.
//
// A small declarative command-line parser: each option has a name, a help
// line and a default that --help prints, and a handler that parses its value.
// Every error is one line (`shafts render: --width: expected a positive
// integer, got 'abc'`) so scripts and people see exactly what was wrong.
#pragma once
#include <algorithm>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace shafts::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Option {
  std::string name;        // "--width"
  std::string short_name;  // "-o" or ""
  std::string value_name;  // "W"; empty for a flag
  std::string help;
  std::string default_text;                       // shown in --help; empty: none
  std::function<void(const std::string&)> parse;  // flags get ""
};

struct Command {
  std::string name;             // "render"
  std::string summary;          // one line
  std::string positional_name;  // "[SCENE]" or ""
  size_t max_positional = 0;
  std::vector<Option> options;
  std::vector<std::string> positional;  // filled by parse()
  // The document the help ends with a pointer to ("See engine/app/README.md."):
  // a file of the source tree, relative to its root; "": none.
  std::string see_also;
};

// Parses args (after the subcommand name). Returns false when --help or
// --version was given (printed to stdout). Throws UsageError on bad input.
bool parse(Command& cmd, const std::vector<std::string>& args);
std::string help_text(const Command& cmd);

// Value parsers that throw UsageError naming the option.
int parse_int(const std::string& option, const std::string& v, int min, int max);
double parse_double(const std::string& option, const std::string& v, double min, double max);
std::string parse_choice(const std::string& option, const std::string& v,
                         const std::vector<std::string>& choices);
// "NAME=FORMAT" (`--image-format`): a graph image's name and a Vulkan format
// name, with or without VK_FORMAT_ (the graph checks that the image exists
// and that its passes can use the format).
std::pair<std::string, std::string> parse_image_format(const std::string& option,
                                                       const std::string& v);
// "on" or "off".
bool parse_on_off(const std::string& option, const std::string& v);

// A comma list ("8,16,32", "on,off"; `bench`'s sweeps): its items in order.
// An empty item ("a,,b", a comma at either end) is refused here, naming the
// option, rather than reaching an item parser whose message would quote ''.
std::vector<std::string> split_list(const std::string& option, const std::string& v);
[[noreturn]] void throw_repeated_item(const std::string& option, const std::string& item);

// A comma list whose items `item` parses (a parser above, which throws
// naming the option): the values in the order given. A value given twice
// is refused (a sweep would measure it twice under one name), whatever its
// spelling ("0.5,0.50"); allow_repeats keeps it (a vector's components).
template <class ItemParser>
auto parse_list(const std::string& option, const std::string& v, ItemParser&& item,
                bool allow_repeats = false) {
  using T = std::decay_t<std::invoke_result_t<ItemParser&, const std::string&>>;
  std::vector<T> out;
  for (const std::string& text : split_list(option, v)) {
    T x = item(text);
    if (!allow_repeats && std::find(out.begin(), out.end(), x) != out.end())
      throw_repeated_item(option, text);
    out.push_back(std::move(x));
  }
  return out;
}

// A comma list of `choices` (parse_choice for each item), in the order given.
std::vector<std::string> parse_choice_list(const std::string& option, const std::string& v,
                                           const std::vector<std::string>& choices);
// A comma list of on and off (`on,off`: both, in that order).
std::vector<bool> parse_on_off_list(const std::string& option, const std::string& v);

}  // namespace shafts::cli
