#include "engine/core/text.h"

#include <cstdint>

namespace shafts {

std::string escape_controls(const std::string& text) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (char c : text) {
    if (uint8_t(c) < 0x20 || c == 0x7f)
      out += {'\\', 'x', hex[uint8_t(c) >> 4], hex[uint8_t(c) & 15]};
    else
      out += c;
  }
  return out;
}

std::string one_line(const std::string& text) {
  std::string out;
  bool line_break = false;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      line_break = true;
      continue;
    }
    if (c == '\t') c = ' ';
    if (c == ' ' && (line_break || out.empty() || out.back() == ' ')) continue;
    if (line_break && !out.empty()) {
      while (out.back() == ' ') out.pop_back();
      out += out.back() == ':' ? " " : "; ";
    }
    line_break = false;
    if (uint8_t(c) < 0x20 || c == 0x7f)
      out += escape_controls(std::string(1, c));
    else
      out += c;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

std::string url_decode(const std::string& uri) {
  auto nibble = [](char c) -> uint8_t {
    if (c >= '0' && c <= '9') return uint8_t(c - '0');
    if (c >= 'a' && c <= 'f') return uint8_t(c - 'a' + 10);
    if (c >= 'A' && c <= 'F') return uint8_t(c - 'A' + 10);
    return 0;
  };
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && i + 2 < uri.size()) {
      out += char(nibble(uri[i + 1]) << 4 | nibble(uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

}  // namespace shafts
