// Text for one-line messages, shared by the scene loader and the command line.
#pragma once
#include <string>

namespace shafts {

// Text from outside (a file name, a field or value from a file, an argument)
// as a one-line message shows it: every control byte, newlines included,
// written as \xHH, so the line says exactly which bytes were there.
std::string escape_controls(const std::string& text);

}  // namespace shafts
