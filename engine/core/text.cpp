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

}  // namespace shafts
