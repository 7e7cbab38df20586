// Text for one-line messages, and uris as the scene loader reads them; shared
// by the scene loader and the command line.
#pragma once
#include <string>

namespace shafts {

// Text from outside (a file name, a field or value from a file, an argument)
// as a one-line message shows it: every control byte, newlines included,
// written as \xHH, so the line says exactly which bytes were there.
std::string escape_controls(const std::string& text);

// A message that may span lines (a library's, or one of ours listing
// problems) as one line, so that a log keeps one line per message:
// "a:\n  b\n  c" -> "a: b; c". Line breaks with the indentation around them
// join the lines ("; ", or " " after a ':'), tabs and runs of spaces become
// one space, none is left at either end, and other control bytes are written
// as \xHH (a NUL would cut what() short, an ESC talks to the terminal).
std::string one_line(const std::string& text);

// A glTF uri's file name, decoded exactly as tinygltf decodes it (its
// dlib::urldecode), so that a check names the file tinygltf then reads: '+'
// is a space, and a '%' takes the next two characters, a non-hex digit
// counting as 0 ("%zz" is a NUL byte).
std::string url_decode(const std::string& uri);

}  // namespace shafts
